#pragma once
// An in-process stand-in for a V4L2 capture driver (videobuf2 semantics), behind V4l2Api, so
// that V4l2FrameSource runs unchanged in tests and in `brdf-sensor --simulate`.
//
// It follows the kernel API's behaviour, including its errno values:
//  * buffer states: dequeued (owned by the application) -> QBUF -> queued -> filled by the
//    sensor -> done -> DQBUF -> dequeued. QBUF of a buffer that is not dequeued, or an index
//    out of range, is EINVAL. DQBUF with nothing done is EAGAIN (the fd is non-blocking); while
//    not streaming it is EINVAL. STREAMOFF returns every buffer to the application.
//  * S_FMT adjusts the request to the sensor's one format (as real drivers do) and is EBUSY
//    while buffers exist; REQBUFS grants at most max_buffers, is EBUSY while streaming or while
//    buffers are still mapped, and REQBUFS(0) frees them. mmap needs a QUERYBUF cookie.
//  * poll: POLLIN when a buffer is done, POLLERR when not streaming or when no buffer is queued.
//  * the sensor delivers one frame per period from STREAMON; with no buffer queued by the
//    frame's time (QBUF'ed before it) the frame is dropped by the "driver" and its sequence
//    number is consumed, as vb2 drivers do: an application behind a real-time clock loses
//    frames, it does not get them late.
// Time: poll() moves the Clock to the instant of the next frame (FakeClock jumps there;
// SystemClock really sleeps, for real-time pacing) or to its deadline.
//
// Faults are scripted per sensor frame (frame k is the k-th frame after the first STREAMON):
// dropped frames, stalls (frames lost while the sensor is silent, long enough to time out a
// poll), EIO (or any errno) from DQBUF, V4L2_BUF_FLAG_ERROR, short payloads, EINTR from poll.
// Any call can also be made to fail with a given errno (inject()).
#include <cstdint>
#include <functional>
#include <vector>

#include "firmware/drivers/clock.h"
#include "firmware/drivers/v4l2_api.h"

namespace brdf::fw {

enum class FrameFault : std::uint8_t {
  kNone,
  kDrop,           // `count` frames never delivered (sequence numbers consumed)
  kStall,          // the sensor is silent for `count` frames (sequence numbers consumed)
  kDqbufError,     // DQBUF of this frame fails with `err` (EIO by default); the frame is lost
  kErrorFlag,      // delivered with V4L2_BUF_FLAG_ERROR
  kShortBuffer,    // delivered with bytesused = half the image
  kInterruptPoll,  // the poll() that would deliver this frame fails once with EINTR
};

struct ScriptedFault {
  std::uint64_t frame = 0;
  FrameFault fault = FrameFault::kNone;
  std::uint32_t count = 1;  // frames affected (kDrop, kStall)
  int err = 5;              // errno for kDqbufError (EIO)
};

// How the driver fills v4l2_buffer.sequence (real drivers differ).
enum class SequenceMode : std::uint8_t {
  kCounter,        // counts every sensor frame, delivered or dropped (vb2 drivers)
  kStuck,          // always first_raw_sequence (a driver that never sets it)
  kDeliveredOnly,  // counts only the buffers it fills (drops leave no jump)
};

struct FakeV4l2Config {
  std::uint32_t width = 384;
  std::uint32_t height = 103;
  std::uint32_t fourcc = 0x20363159;    // V4L2_PIX_FMT_Y16
  std::uint32_t row_padding_bytes = 0;  // bytesperline = 2 * width + padding
  std::uint32_t max_buffers = 8;
  std::int64_t frame_period_ns = 10'000'000;
  std::uint64_t frame_limit = ~std::uint64_t{0};  // the sensor stops after this many frames
  std::uint32_t first_raw_sequence = 0;           // the driver counter's value at STREAMON
  std::uint32_t capabilities = 0x84000001;        // DEVICE_CAPS | STREAMING | VIDEO_CAPTURE
  bool monotonic_timestamps = true;
  SequenceMode sequence_mode = SequenceMode::kCounter;
  // Stamps at the start of exposure (V4L2_BUF_FLAG_TSTAMP_SRC_SOE), soe_lead_ns before the
  // frame's end-of-frame instant; false: end-of-frame stamps (V4L2_BUF_FLAG_TSTAMP_SRC_EOF).
  bool timestamp_soe = false;
  std::int64_t soe_lead_ns = 0;
};

// Fills frame `frame` (band b, pixel x at pixels[b * stride_px + x]).
using FrameGenerator =
    std::function<void(std::uint64_t frame, std::uint16_t* pixels, std::uint32_t stride_px)>;

class FakeV4l2Device final : public V4l2Api {
 public:
  enum class Call : std::uint8_t {
    kOpen,
    kQuerycap,
    kSFmt,
    kReqbufs,
    kQuerybuf,
    kMmap,
    kQbuf,
    kDqbuf,
    kStreamon,
    kStreamoff,
    kPoll,
    kCount
  };

  FakeV4l2Device(Clock& clock, FakeV4l2Config config, FrameGenerator generator = {});

  // Faults must be added in increasing frame order before streaming reaches them.
  void script(ScriptedFault fault);
  // The next `times` calls of `call` fail with `err`.
  void inject(Call call, int err, int times = 1);

  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  void* mmap(std::size_t length, int fd, off_t offset) override;
  int munmap(void* address, std::size_t length) override;
  int poll(int fd, short events, int timeout_ms, short* revents) override;

  struct Stats {
    std::uint64_t frames_elapsed = 0;    // sensor frames whose time has come
    std::uint64_t frames_delivered = 0;  // filled into a buffer (good or flagged)
    std::uint64_t driver_drops = 0;      // no buffer queued when the frame came
    std::uint64_t scripted_lost = 0;     // lost by a scripted drop, stall or DQBUF error
    std::uint64_t streamon = 0;
    std::uint64_t streamoff = 0;
    std::uint64_t poll_timeouts = 0;  // polls that expired with frames still to come
  };
  const Stats& stats() const { return stats_; }
  bool is_open() const { return open_; }
  // Every frame of frame_limit has come and nothing is left to dequeue.
  bool exhausted() const { return next_frame_ >= config_.frame_limit && done_fifo_.empty(); }
  bool streaming() const { return streaming_; }
  std::size_t buffer_count() const { return buffers_.size(); }
  int mapped_count() const;
  // Sensor frame captured in buffer `index` (for tests that check what came through).
  std::uint64_t frame_in_buffer(std::size_t index) const { return buffers_.at(index).frame; }

 private:
  enum class BufState : std::uint8_t { kDequeued, kQueued, kDone };
  struct Buffer {
    std::vector<std::uint8_t> memory;
    BufState state = BufState::kDequeued;
    int mappings = 0;
    std::uint32_t raw_sequence = 0;
    std::uint32_t bytesused = 0;
    std::uint32_t flags = 0;
    std::int64_t timestamp_ns = 0;
    std::uint64_t frame = 0;
    int dqbuf_errno = 0;            // DQBUF of this buffer fails with it (scripted)
    std::int64_t queued_at_ns = 0;  // when QBUF gave it to the driver
  };

  bool take_injected(Call call);
  std::uint32_t bytesperline() const { return 2 * config_.width + config_.row_padding_bytes; }
  std::uint32_t sizeimage() const { return bytesperline() * config_.height; }
  std::int64_t frame_time_ns(std::uint64_t frame) const {
    return stream_epoch_ns_ + static_cast<std::int64_t>(frame + 1) * config_.frame_period_ns;
  }
  const ScriptedFault* fault_for(std::uint64_t frame);
  // Processes sensor frame next_frame_; returns true when it landed in a done buffer.
  bool sensor_frame();

  Clock& clock_;
  FakeV4l2Config config_;
  FrameGenerator generator_;
  std::vector<ScriptedFault> faults_;
  std::size_t next_fault_ = 0;
  struct Injection {
    int err = 0;
    int times = 0;
  };
  Injection injected_[static_cast<int>(Call::kCount)] = {};

  static constexpr int kFd = 1000;
  bool open_ = false;
  bool streaming_ = false;
  bool format_set_ = false;
  std::vector<Buffer> buffers_;
  std::vector<std::size_t> queued_fifo_;  // capacity reserved at REQBUFS: no allocation later
  std::vector<std::size_t> done_fifo_;
  bool epoch_set_ = false;
  std::int64_t stream_epoch_ns_ = 0;
  std::uint64_t next_frame_ = 0;
  std::uint32_t raw_sequence_ = 0;
  std::uint64_t lost_until_frame_ = 0;  // frames before this one are lost (drop, stall)
  std::uint64_t interrupted_frame_ = ~std::uint64_t{0};
  Stats stats_;
};

}  // namespace brdf::fw
