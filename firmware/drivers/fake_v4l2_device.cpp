#include "firmware/drivers/fake_v4l2_device.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace brdf::fw {
namespace {

constexpr int kOffsetShift = 20;  // QUERYBUF cookie: buffer index << 20

int fail(int err) {
  errno = err;
  return -1;
}

}  // namespace

FakeV4l2Device::FakeV4l2Device(Clock& clock, FakeV4l2Config config, FrameGenerator generator)
    : clock_(clock), config_(config), generator_(std::move(generator)) {}

void FakeV4l2Device::script(ScriptedFault fault) { faults_.push_back(fault); }

void FakeV4l2Device::inject(Call call, int err, int times) {
  injected_[static_cast<int>(call)] = {err, times};
}

bool FakeV4l2Device::take_injected(Call call) {
  Injection& inj = injected_[static_cast<int>(call)];
  if (inj.times <= 0) return false;
  --inj.times;
  errno = inj.err;
  return true;
}

int FakeV4l2Device::mapped_count() const {
  int n = 0;
  for (const Buffer& b : buffers_) n += b.mappings;
  return n;
}

int FakeV4l2Device::open(const char* /*path*/, int /*flags*/) {
  if (take_injected(Call::kOpen)) return -1;
  if (open_) return fail(EBUSY);  // the sensor node allows one streaming owner
  open_ = true;
  return kFd;
}

int FakeV4l2Device::close(int fd) {
  if (fd != kFd || !open_) return fail(EBADF);
  open_ = false;
  streaming_ = false;
  format_set_ = false;
  queued_fifo_.clear();
  done_fifo_.clear();
  // As in the kernel, mappings outlive the descriptor; the memory goes with the last munmap.
  if (mapped_count() == 0) buffers_.clear();
  return 0;
}

const ScriptedFault* FakeV4l2Device::fault_for(std::uint64_t frame) {
  while (next_fault_ < faults_.size() && faults_[next_fault_].frame < frame) ++next_fault_;
  if (next_fault_ < faults_.size() && faults_[next_fault_].frame == frame)
    return &faults_[next_fault_++];
  return nullptr;
}

bool FakeV4l2Device::sensor_frame() {
  const std::uint64_t k = next_frame_++;
  ++stats_.frames_elapsed;
  // The counter value this frame gets, per the driver's habit (sequence_mode).
  const std::uint32_t raw =
      config_.sequence_mode == SequenceMode::kStuck           ? config_.first_raw_sequence
      : config_.sequence_mode == SequenceMode::kDeliveredOnly ? raw_sequence_
                                                              : raw_sequence_++;
  const ScriptedFault* f = fault_for(k);
  // A scripted loss covers sensor frames [frame, frame + count), whatever the stream does
  // meanwhile: a silent sensor stays silent across a restart.
  if (f != nullptr && (f->fault == FrameFault::kDrop || f->fault == FrameFault::kStall))
    lost_until_frame_ = f->frame + std::max<std::uint32_t>(f->count, 1);
  if (k < lost_until_frame_) {
    ++stats_.scripted_lost;
    return false;
  }
  // A frame needs a buffer queued before its time: one given back later (the application was
  // behind, with a real-time clock) came too late for it, as on the hardware.
  if (queued_fifo_.empty() || buffers_[queued_fifo_.front()].queued_at_ns > frame_time_ns(k)) {
    ++stats_.driver_drops;
    return false;
  }
  const std::size_t index = queued_fifo_.front();
  queued_fifo_.erase(queued_fifo_.begin());
  Buffer& b = buffers_[index];
  auto* pixels = reinterpret_cast<std::uint16_t*>(b.memory.data());
  if (generator_) {
    generator_(k, pixels, bytesperline() / 2);
  } else {
    // A recognisable default: every pixel holds the frame number's low 15 bits.
    std::fill_n(pixels, sizeimage() / 2, static_cast<std::uint16_t>(k & 0x7FFF));
  }
  if (config_.sequence_mode == SequenceMode::kDeliveredOnly) ++raw_sequence_;
  b.raw_sequence = raw;
  b.timestamp_ns = frame_time_ns(k) - (config_.timestamp_soe ? config_.soe_lead_ns : 0);
  b.bytesused = sizeimage();
  b.flags = 0;
  b.frame = k;
  b.dqbuf_errno = 0;
  if (f != nullptr) {
    if (f->fault == FrameFault::kErrorFlag) b.flags |= V4L2_BUF_FLAG_ERROR;
    if (f->fault == FrameFault::kShortBuffer) b.bytesused = sizeimage() / 2;
    if (f->fault == FrameFault::kDqbufError) b.dqbuf_errno = f->err;
  }
  b.state = BufState::kDone;
  done_fifo_.push_back(index);
  ++stats_.frames_delivered;
  return true;
}

int FakeV4l2Device::poll(int fd, short /*events*/, int timeout_ms, short* revents) {
  *revents = 0;
  if (fd != kFd || !open_) return fail(EBADF);
  if (take_injected(Call::kPoll)) return -1;
  if (!streaming_ || (done_fifo_.empty() && queued_fifo_.empty())) {
    *revents = POLLERR;
    return 1;
  }
  if (!done_fifo_.empty()) {
    *revents = POLLIN;
    return 1;
  }
  const std::int64_t deadline =
      clock_.monotonic_ns() + static_cast<std::int64_t>(timeout_ms) * kNsPerMillisecond;
  for (;;) {
    if (next_frame_ >= config_.frame_limit || frame_time_ns(next_frame_) > deadline) {
      clock_.sleep_until(deadline);
      if (next_frame_ < config_.frame_limit) ++stats_.poll_timeouts;
      return 0;
    }
    if (next_fault_ < faults_.size() && faults_[next_fault_].frame == next_frame_ &&
        faults_[next_fault_].fault == FrameFault::kInterruptPoll &&
        interrupted_frame_ != next_frame_) {
      interrupted_frame_ = next_frame_;  // a signal arrives while waiting for this frame
      return fail(EINTR);
    }
    clock_.sleep_until(frame_time_ns(next_frame_));
    if (sensor_frame()) {
      *revents = POLLIN;
      return 1;
    }
  }
}

void* FakeV4l2Device::mmap(std::size_t length, int fd, off_t offset) {
  if (take_injected(Call::kMmap)) return nullptr;
  if (fd != kFd || !open_) {
    errno = EBADF;
    return nullptr;
  }
  const auto index = static_cast<std::size_t>(offset >> kOffsetShift);
  if (offset < 0 || (static_cast<off_t>(index) << kOffsetShift) != offset ||
      index >= buffers_.size() || length == 0 || length > buffers_[index].memory.size()) {
    errno = EINVAL;
    return nullptr;
  }
  ++buffers_[index].mappings;
  return buffers_[index].memory.data();
}

int FakeV4l2Device::munmap(void* address, std::size_t /*length*/) {
  for (Buffer& b : buffers_) {
    if (b.memory.data() == address && b.mappings > 0) {
      --b.mappings;
      if (!open_ && mapped_count() == 0) buffers_.clear();
      return 0;
    }
  }
  return fail(EINVAL);
}

int FakeV4l2Device::ioctl(int fd, unsigned long request, void* arg) {
  if (fd != kFd || !open_) return fail(EBADF);
  switch (request) {
    case VIDIOC_QUERYCAP: {
      if (take_injected(Call::kQuerycap)) return -1;
      auto* cap = static_cast<v4l2_capability*>(arg);
      *cap = v4l2_capability{};
      std::snprintf(reinterpret_cast<char*>(cap->driver), sizeof cap->driver, "fake-lwir");
      std::snprintf(reinterpret_cast<char*>(cap->card), sizeof cap->card,
                    "Fake LWIR push-broom sensor");
      std::snprintf(reinterpret_cast<char*>(cap->bus_info), sizeof cap->bus_info,
                    "platform:fake-lwir");
      cap->version = 0x00060100;
      cap->capabilities = config_.capabilities;
      cap->device_caps = config_.capabilities & ~std::uint32_t{V4L2_CAP_DEVICE_CAPS};
      return 0;
    }
    case VIDIOC_G_FMT:
    case VIDIOC_S_FMT: {
      auto* fmt = static_cast<v4l2_format*>(arg);
      if (fmt->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      if (request == VIDIOC_S_FMT) {
        if (take_injected(Call::kSFmt)) return -1;
        if (!buffers_.empty()) return fail(EBUSY);
        format_set_ = true;
      }
      // The sensor has one mode: whatever was asked, the reply describes it.
      v4l2_pix_format& pix = fmt->fmt.pix;
      pix.width = config_.width;
      pix.height = config_.height;
      pix.pixelformat = config_.fourcc;
      pix.field = V4L2_FIELD_NONE;
      pix.bytesperline = bytesperline();
      pix.sizeimage = sizeimage();
      pix.colorspace = V4L2_COLORSPACE_RAW;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      if (take_injected(Call::kReqbufs)) return -1;
      auto* req = static_cast<v4l2_requestbuffers*>(arg);
      if (req->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || req->memory != V4L2_MEMORY_MMAP)
        return fail(EINVAL);
      if (streaming_) return fail(EBUSY);
      if (mapped_count() > 0) return fail(EBUSY);  // "memory in use, cannot free"
      buffers_.clear();
      queued_fifo_.clear();
      done_fifo_.clear();
      const std::uint32_t granted = std::min(req->count, config_.max_buffers);
      const std::size_t bytes = (std::size_t{sizeimage()} + 4095) / 4096 * 4096;
      buffers_.resize(granted);
      for (Buffer& b : buffers_) b.memory.assign(bytes, 0);
      queued_fifo_.reserve(granted);
      done_fifo_.reserve(granted);
      req->count = granted;
      req->capabilities = V4L2_BUF_CAP_SUPPORTS_MMAP;
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      if (take_injected(Call::kQuerybuf)) return -1;
      auto* buf = static_cast<v4l2_buffer*>(arg);
      if (buf->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buf->index >= buffers_.size())
        return fail(EINVAL);
      const Buffer& b = buffers_[buf->index];
      buf->memory = V4L2_MEMORY_MMAP;
      buf->length = static_cast<std::uint32_t>(b.memory.size());
      buf->m.offset = buf->index << kOffsetShift;
      buf->flags = (b.state == BufState::kQueued ? V4L2_BUF_FLAG_QUEUED : 0u) |
                   (b.state == BufState::kDone ? V4L2_BUF_FLAG_DONE : 0u);
      buf->bytesused = b.bytesused;
      return 0;
    }
    case VIDIOC_QBUF: {
      if (take_injected(Call::kQbuf)) return -1;
      auto* buf = static_cast<v4l2_buffer*>(arg);
      if (buf->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buf->memory != V4L2_MEMORY_MMAP ||
          buf->index >= buffers_.size())
        return fail(EINVAL);
      Buffer& b = buffers_[buf->index];
      if (b.state != BufState::kDequeued) return fail(EINVAL);  // already queued
      b.state = BufState::kQueued;
      b.queued_at_ns = clock_.monotonic_ns();
      queued_fifo_.push_back(buf->index);
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto* buf = static_cast<v4l2_buffer*>(arg);
      if (buf->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buf->memory != V4L2_MEMORY_MMAP)
        return fail(EINVAL);
      if (!streaming_) return fail(EINVAL);
      if (take_injected(Call::kDqbuf)) return -1;
      if (done_fifo_.empty()) return fail(EAGAIN);
      const std::size_t index = done_fifo_.front();
      done_fifo_.erase(done_fifo_.begin());
      Buffer& b = buffers_[index];
      if (b.dqbuf_errno != 0) {
        // The frame is lost; the driver keeps the buffer and fills it again.
        const int err = b.dqbuf_errno;
        b.dqbuf_errno = 0;
        b.state = BufState::kQueued;
        queued_fifo_.push_back(index);
        ++stats_.scripted_lost;
        return fail(err);
      }
      b.state = BufState::kDequeued;
      buf->index = static_cast<std::uint32_t>(index);
      buf->bytesused = b.bytesused;
      buf->flags =
          b.flags |
          (config_.monotonic_timestamps ? V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC
                                        : V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN) |
          (config_.timestamp_soe ? V4L2_BUF_FLAG_TSTAMP_SRC_SOE : V4L2_BUF_FLAG_TSTAMP_SRC_EOF);
      buf->field = V4L2_FIELD_NONE;
      buf->timestamp.tv_sec = static_cast<time_t>(b.timestamp_ns / kNsPerSecond);
      buf->timestamp.tv_usec = static_cast<suseconds_t>((b.timestamp_ns % kNsPerSecond) / 1000);
      buf->sequence = b.raw_sequence;
      buf->length = static_cast<std::uint32_t>(b.memory.size());
      buf->m.offset = buf->index << kOffsetShift;
      return 0;
    }
    case VIDIOC_STREAMON: {
      if (take_injected(Call::kStreamon)) return -1;
      if (*static_cast<int*>(arg) != V4L2_BUF_TYPE_VIDEO_CAPTURE || buffers_.empty())
        return fail(EINVAL);
      if (streaming_) return 0;
      streaming_ = true;
      ++stats_.streamon;
      const std::int64_t now = clock_.monotonic_ns();
      if (!epoch_set_) {
        epoch_set_ = true;
        stream_epoch_ns_ = now;
        next_frame_ = 0;
      } else {
        // The sensor free-runs: frames that came while not streaming are gone.
        const auto passed =
            static_cast<std::uint64_t>((now - stream_epoch_ns_) / config_.frame_period_ns);
        next_frame_ = std::max(next_frame_, passed);
      }
      raw_sequence_ = config_.first_raw_sequence;
      return 0;
    }
    case VIDIOC_STREAMOFF: {
      if (take_injected(Call::kStreamoff)) return -1;
      if (*static_cast<int*>(arg) != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      if (streaming_) ++stats_.streamoff;
      streaming_ = false;
      for (Buffer& b : buffers_) {
        b.state = BufState::kDequeued;
        b.dqbuf_errno = 0;
      }
      queued_fifo_.clear();
      done_fifo_.clear();
      return 0;
    }
    default: return fail(ENOTTY);
  }
}

}  // namespace brdf::fw
