// V4l2FrameSource against FakeV4l2Device, which follows videobuf2's buffer state machine and
// errno values. Reference: the V4L2 uAPI (Documentation/userspace-api/media/v4l/: vidioc-reqbufs,
// vidioc-qbuf, vidioc-streamon, func-poll, buffer.rst). Exact integer expectations throughout.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <poll.h>

#include <cerrno>
#include <string>

#include "firmware/drivers/fake_v4l2_device.h"
#include "firmware/drivers/v4l2_frame_source.h"

namespace brdf::fw {
namespace {

constexpr std::int64_t kPeriod = 10 * kNsPerMillisecond;

// Pixel value that identifies (frame, band, pixel) within 16 bits.
std::uint16_t pattern(std::uint64_t frame, std::uint32_t band, std::uint32_t x) {
  return static_cast<std::uint16_t>((frame * 7 + band * 131 + x) & 0xFFFF);
}

FrameGenerator pattern_generator(std::uint32_t width, std::uint32_t height) {
  return [width, height](std::uint64_t frame, std::uint16_t* pixels, std::uint32_t stride) {
    for (std::uint32_t b = 0; b < height; ++b)
      for (std::uint32_t x = 0; x < width; ++x) pixels[b * stride + x] = pattern(frame, b, x);
  };
}

struct Rig {
  explicit Rig(FakeV4l2Config fc = {}, V4l2Config vc = {})
      : device(clock, fc, pattern_generator(fc.width, fc.height)), source(device, clock, vc) {}
  FakeClock clock;
  FakeV4l2Device device;
  V4l2FrameSource source;
};

V4l2Config small_config() {
  V4l2Config c;
  c.width = 16;
  c.height = 5;
  return c;
}
FakeV4l2Config small_fake() {
  FakeV4l2Config c;
  c.width = 16;
  c.height = 5;
  return c;
}

TEST(V4l2FrameSource, StreamsFramesInOrderWithTimestampsAndContent) {
  Rig rig(small_fake(), small_config());
  const std::int64_t t0 = rig.clock.monotonic_ns();
  ASSERT_EQ(rig.source.start(), Status::kOk) << rig.source.last_error();
  EXPECT_EQ(rig.source.buffers_granted(), 8u);
  EXPECT_EQ(rig.device.mapped_count(), 8);
  for (std::uint64_t k = 0; k < 20; ++k) {
    Frame f;
    ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
    EXPECT_EQ(f.sequence, k);
    // Frame k arrives at the stream epoch + (k + 1) periods (microsecond timeval resolution).
    EXPECT_EQ(f.timestamp_ns, t0 + static_cast<std::int64_t>(k + 1) * kPeriod);
    EXPECT_EQ(f.width, 16u);
    EXPECT_EQ(f.height, 5u);
    EXPECT_EQ(f.stride_px, 16u);
    for (std::uint32_t b = 0; b < 5; ++b)
      for (std::uint32_t x = 0; x < 16; ++x)
        ASSERT_EQ(f.pixels[b * f.stride_px + x], pattern(k, b, x)) << k << " " << b << " " << x;
    ASSERT_EQ(rig.source.requeue(f), Status::kOk);
  }
  rig.source.stop();
  // RAII: every mapping undone, buffers freed, descriptor closed.
  EXPECT_EQ(rig.device.mapped_count(), 0);
  EXPECT_EQ(rig.device.buffer_count(), 0u);
  EXPECT_FALSE(rig.device.is_open());
  EXPECT_EQ(rig.device.stats().streamoff, 1u);
}

TEST(V4l2FrameSource, HonoursBytesPerLinePadding) {
  FakeV4l2Config fc = small_fake();
  fc.row_padding_bytes = 64;
  Rig rig(fc, small_config());
  ASSERT_EQ(rig.source.start(), Status::kOk) << rig.source.last_error();
  EXPECT_EQ(rig.source.format().bytesperline, 2u * 16 + 64);
  Frame f;
  ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
  EXPECT_EQ(f.stride_px, 16u + 32);
  for (std::uint32_t b = 0; b < 5; ++b)
    for (std::uint32_t x = 0; x < 16; ++x)
      EXPECT_EQ(f.pixels[b * f.stride_px + x], pattern(0, b, x));
}

TEST(V4l2FrameSource, RefusesFewerBuffersThanTheMinimumAndReleasesThem) {
  FakeV4l2Config fc = small_fake();
  fc.max_buffers = 2;
  Rig rig(fc, small_config());
  EXPECT_EQ(rig.source.start(), Status::kNoMemory);
  EXPECT_NE(std::string(rig.source.last_error()).find("granted 2 buffers of 8 asked, 3 needed"),
            std::string::npos)
      << rig.source.last_error();
  EXPECT_EQ(rig.device.buffer_count(), 0u);
  EXPECT_FALSE(rig.device.is_open());
}

TEST(V4l2FrameSource, RefusesAFormatTheDriverAdjusted) {
  FakeV4l2Config fc = small_fake();
  fc.width = 12;
  Rig rig(fc, small_config());
  EXPECT_EQ(rig.source.start(), Status::kUnsupported);
  EXPECT_NE(std::string(rig.source.last_error()).find("driver set 12x5"), std::string::npos)
      << rig.source.last_error();
  EXPECT_FALSE(rig.device.is_open());
}

TEST(V4l2FrameSource, RefusesADeviceWithoutStreamingCapture) {
  FakeV4l2Config fc = small_fake();
  fc.capabilities = V4L2_CAP_DEVICE_CAPS | V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
  Rig rig(fc, small_config());
  EXPECT_EQ(rig.source.start(), Status::kUnsupported);
  EXPECT_FALSE(rig.device.is_open());
}

TEST(V4l2FrameSource, MapsErrnoOfEachStartStepAndCleansUp) {
  struct Case {
    FakeV4l2Device::Call call;
    int err;
    Status expected;
  };
  const Case cases[] = {
      {FakeV4l2Device::Call::kOpen, ENOENT, Status::kNoDevice},
      {FakeV4l2Device::Call::kOpen, EACCES, Status::kPermission},
      {FakeV4l2Device::Call::kQuerycap, ENOTTY, Status::kUnsupported},
      {FakeV4l2Device::Call::kSFmt, EBUSY, Status::kBusy},
      {FakeV4l2Device::Call::kReqbufs, ENOMEM, Status::kNoMemory},
      {FakeV4l2Device::Call::kQuerybuf, EINVAL, Status::kInvalid},
      {FakeV4l2Device::Call::kMmap, ENOMEM, Status::kNoMemory},
      {FakeV4l2Device::Call::kQbuf, EIO, Status::kIoError},
      {FakeV4l2Device::Call::kStreamon, ENOSPC, Status::kIoError},
  };
  for (const Case& c : cases) {
    Rig rig(small_fake(), small_config());
    rig.device.inject(c.call, c.err);
    EXPECT_EQ(rig.source.start(), c.expected) << static_cast<int>(c.call);
    EXPECT_NE(std::string(rig.source.last_error()).find("errno " + std::to_string(c.err)),
              std::string::npos)
        << rig.source.last_error();
    EXPECT_EQ(rig.device.mapped_count(), 0) << static_cast<int>(c.call);
    EXPECT_EQ(rig.device.buffer_count(), 0u) << static_cast<int>(c.call);
    EXPECT_FALSE(rig.device.is_open()) << static_cast<int>(c.call);
    EXPECT_FALSE(rig.source.streaming());
  }
}

TEST(V4l2FrameSource, DroppedFramesShowAsASequenceJump) {
  Rig rig(small_fake(), small_config());
  rig.device.script({5, FrameFault::kDrop, 3});
  ASSERT_EQ(rig.source.start(), Status::kOk);
  const std::uint64_t expected[] = {0, 1, 2, 3, 4, 8, 9, 10};
  for (const std::uint64_t e : expected) {
    Frame f;
    ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
    EXPECT_EQ(f.sequence, e);
    EXPECT_EQ(f.pixels[0], pattern(e, 0, 0));
    rig.source.requeue(f);
  }
}

TEST(V4l2FrameSource, TimeoutIsBoundedAndExact) {
  FakeV4l2Config fc = small_fake();
  fc.frame_limit = 3;
  Rig rig(fc, small_config());
  ASSERT_EQ(rig.source.start(), Status::kOk);
  Frame f;
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
    rig.source.requeue(f);
  }
  const std::int64_t before = rig.clock.monotonic_ns();
  EXPECT_EQ(rig.source.dequeue(std::chrono::milliseconds(50), f), Status::kTimeout);
  EXPECT_EQ(rig.clock.monotonic_ns() - before, 50 * kNsPerMillisecond);
}

TEST(V4l2FrameSource, AStallTimesOutThenResumesWithTheLostRangeAsAJump) {
  Rig rig(small_fake(), small_config());
  rig.device.script({5, FrameFault::kStall, 10});  // frames 5..14 never come (100 ms)
  ASSERT_EQ(rig.source.start(), Status::kOk);
  Frame f;
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(30), f), Status::kOk);
    rig.source.requeue(f);
  }
  // Frame 4 came at +50 ms; frame 15 comes at +160 ms. 30 ms waits end at +80, +110, +140.
  int timeouts = 0;
  Status s;
  while ((s = rig.source.dequeue(std::chrono::milliseconds(30), f)) == Status::kTimeout) ++timeouts;
  ASSERT_EQ(s, Status::kOk);
  EXPECT_EQ(timeouts, 3);
  EXPECT_EQ(f.sequence, 15u);
}

TEST(V4l2FrameSource, DqbufEioLosesExactlyThatFrame) {
  Rig rig(small_fake(), small_config());
  rig.device.script({3, FrameFault::kDqbufError, 1, EIO});
  ASSERT_EQ(rig.source.start(), Status::kOk);
  Frame f;
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
    rig.source.requeue(f);
  }
  EXPECT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kIoError);
  EXPECT_NE(std::string(rig.source.last_error()).find("VIDIOC_DQBUF"), std::string::npos);
  EXPECT_NE(std::string(rig.source.last_error()).find("errno 5"), std::string::npos);
  ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
  EXPECT_EQ(f.sequence, 4u);
}

TEST(V4l2FrameSource, ErrorFlagAndShortPayloadAreCorruptAndGivenBack) {
  Rig rig(small_fake(), small_config());
  rig.device.script({2, FrameFault::kErrorFlag});
  rig.device.script({4, FrameFault::kShortBuffer});
  ASSERT_EQ(rig.source.start(), Status::kOk);
  Frame f;
  std::uint64_t good = 0;
  for (std::uint64_t k = 0; k < 30; ++k) {
    const Status s = rig.source.dequeue(std::chrono::milliseconds(100), f);
    if (k == 2 || k == 4) {
      ASSERT_EQ(s, Status::kCorrupt) << k;
      EXPECT_EQ(f.sequence, k);
      EXPECT_EQ(f.buffer_index, -1);
      const std::string why = rig.source.last_error();
      EXPECT_NE(why.find(k == 2 ? "V4L2_BUF_FLAG_ERROR" : "bytesused 80, image needs 160"),
                std::string::npos)
          << why;
      continue;
    }
    ASSERT_EQ(s, Status::kOk) << k;
    EXPECT_EQ(f.sequence, k);
    rig.source.requeue(f);
    ++good;
  }
  // 30 frames through 8 buffers: the two corrupt buffers went back to the driver.
  EXPECT_EQ(good, 28u);
  EXPECT_EQ(rig.device.stats().driver_drops, 0u);
}

TEST(V4l2FrameSource, RetriesEintrTransparently) {
  Rig rig(small_fake(), small_config());
  rig.device.script({2, FrameFault::kInterruptPoll});
  ASSERT_EQ(rig.source.start(), Status::kOk);
  Frame f;
  for (std::uint64_t k = 0; k < 4; ++k) {
    ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
    EXPECT_EQ(f.sequence, k);
    rig.source.requeue(f);
  }
}

TEST(V4l2FrameSource, UnwrapsThe32BitCounter) {
  FakeV4l2Config fc = small_fake();
  fc.first_raw_sequence = 0xFFFFFFFEu;
  Rig rig(fc, small_config());
  rig.device.script({2, FrameFault::kDrop, 1});  // the drop straddles the wrap
  ASSERT_EQ(rig.source.start(), Status::kOk);
  const std::uint64_t expected[] = {0, 1, 3, 4, 5};
  for (const std::uint64_t e : expected) {
    Frame f;
    ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
    EXPECT_EQ(f.sequence, e);
    rig.source.requeue(f);
  }
}

TEST(V4l2FrameSource, RestartContinuesTheSequenceByElapsedPeriods) {
  Rig rig(small_fake(), small_config());
  ASSERT_EQ(rig.source.start(), Status::kOk);
  Frame f;
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
    rig.source.requeue(f);
  }
  rig.clock.advance_by(35 * kNsPerMillisecond);  // the restart takes a while: +85 ms
  ASSERT_EQ(rig.source.restart(), Status::kOk) << rig.source.last_error();
  EXPECT_EQ(rig.device.stats().streamon, 2u);
  ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
  // Frame 4 at +50 ms; the first frame after STREAMON at +85 ms is sensor frame 8 (+90 ms),
  // the driver counter restarted at 0, and the source continues 4 + round(40 / 10) = 8.
  EXPECT_EQ(f.sequence, 8u);
  EXPECT_EQ(f.pixels[0], pattern(8, 0, 0));
}

TEST(V4l2FrameSource, RequeueOfABufferNotHeldIsRefused) {
  Rig rig(small_fake(), small_config());
  ASSERT_EQ(rig.source.start(), Status::kOk);
  Frame f;
  ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
  ASSERT_EQ(rig.source.requeue(f), Status::kOk);
  EXPECT_EQ(rig.source.requeue(f), Status::kInvalid);
}

TEST(V4l2FrameSource, HoldingEveryBufferIsPollErrNotAHang) {
  Rig rig(small_fake(), small_config());
  ASSERT_EQ(rig.source.start(), Status::kOk);
  Frame held[8];
  for (Frame& f : held)
    ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
  Frame f;
  EXPECT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kIoError);
  EXPECT_NE(std::string(rig.source.last_error()).find("POLLERR"), std::string::npos);
  for (const Frame& h : held) ASSERT_EQ(rig.source.requeue(h), Status::kOk);
  ASSERT_EQ(rig.source.dequeue(std::chrono::milliseconds(100), f), Status::kOk);
  EXPECT_EQ(f.sequence, 8u);
}

// The fake's own kernel semantics, checked call by call.
TEST(FakeV4l2Device, FollowsTheKernelBufferStateMachine) {
  FakeClock clock;
  FakeV4l2Device dev(clock, small_fake());
  const int fd = dev.open("/dev/video0", O_RDWR | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  EXPECT_EQ(dev.open("/dev/video0", O_RDWR), -1);
  EXPECT_EQ(errno, EBUSY);

  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  EXPECT_EQ(dev.ioctl(fd, VIDIOC_DQBUF, &buf), -1);  // not streaming
  EXPECT_EQ(errno, EINVAL);

  v4l2_requestbuffers req{};
  req.count = 4;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_USERPTR;
  EXPECT_EQ(dev.ioctl(fd, VIDIOC_REQBUFS, &req), -1);  // only MMAP
  EXPECT_EQ(errno, EINVAL);
  req.memory = V4L2_MEMORY_MMAP;
  ASSERT_EQ(dev.ioctl(fd, VIDIOC_REQBUFS, &req), 0);
  EXPECT_EQ(req.count, 4u);

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  EXPECT_EQ(dev.ioctl(fd, VIDIOC_S_FMT, &fmt), -1);  // buffers exist
  EXPECT_EQ(errno, EBUSY);

  buf.index = 4;
  EXPECT_EQ(dev.ioctl(fd, VIDIOC_QBUF, &buf), -1);  // index out of range
  EXPECT_EQ(errno, EINVAL);
  buf.index = 0;
  ASSERT_EQ(dev.ioctl(fd, VIDIOC_QBUF, &buf), 0);
  EXPECT_EQ(dev.ioctl(fd, VIDIOC_QBUF, &buf), -1);  // already queued
  EXPECT_EQ(errno, EINVAL);

  v4l2_buffer q{};
  q.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  q.index = 1;
  ASSERT_EQ(dev.ioctl(fd, VIDIOC_QUERYBUF, &q), 0);
  void* p = dev.mmap(q.length, fd, static_cast<off_t>(q.m.offset));
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(dev.mmap(q.length, fd, static_cast<off_t>(q.m.offset) + 1), nullptr);
  EXPECT_EQ(errno, EINVAL);

  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  ASSERT_EQ(dev.ioctl(fd, VIDIOC_STREAMON, &type), 0);
  EXPECT_EQ(dev.ioctl(fd, VIDIOC_REQBUFS, &req), -1);  // streaming
  EXPECT_EQ(errno, EBUSY);
  EXPECT_EQ(dev.ioctl(fd, VIDIOC_DQBUF, &buf), -1);  // nothing done yet, non-blocking
  EXPECT_EQ(errno, EAGAIN);
  short revents = 0;
  ASSERT_EQ(dev.poll(fd, POLLIN, 100, &revents), 1);
  EXPECT_EQ(revents, POLLIN);
  ASSERT_EQ(dev.ioctl(fd, VIDIOC_DQBUF, &buf), 0);
  EXPECT_EQ(buf.index, 0u);
  EXPECT_EQ(buf.sequence, 0u);
  // Only buffer 0 was queued and it is now ours: nothing to wait for.
  ASSERT_EQ(dev.poll(fd, POLLIN, 100, &revents), 1);
  EXPECT_EQ(revents, POLLERR);

  ASSERT_EQ(dev.ioctl(fd, VIDIOC_STREAMOFF, &type), 0);
  req.count = 0;
  EXPECT_EQ(dev.ioctl(fd, VIDIOC_REQBUFS, &req), -1);  // buffer 1 still mapped
  EXPECT_EQ(errno, EBUSY);
  ASSERT_EQ(dev.munmap(p, q.length), 0);
  EXPECT_EQ(dev.ioctl(fd, VIDIOC_REQBUFS, &req), 0);
  EXPECT_EQ(dev.buffer_count(), 0u);
  EXPECT_EQ(dev.ioctl(fd, 0xDEAD, nullptr), -1);
  EXPECT_EQ(errno, ENOTTY);
  EXPECT_EQ(dev.close(fd), 0);
}

}  // namespace
}  // namespace brdf::fw
