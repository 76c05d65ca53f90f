#pragma once
// V4L2 capture with mmap streaming (single-planar V4L2_BUF_TYPE_VIDEO_CAPTURE).
//
// start():  open(O_RDWR | O_NONBLOCK) -> VIDIOC_QUERYCAP (VIDEO_CAPTURE and STREAMING required,
//           device_caps when V4L2_CAP_DEVICE_CAPS) -> VIDIOC_S_FMT (the reply is checked: pixel
//           format, width and height exactly as asked, bytesperline >= 2 * width, sizeimage >=
//           bytesperline * height) -> VIDIOC_REQBUFS (the count really granted is checked
//           against min_buffers) -> VIDIOC_QUERYBUF + mmap per buffer (RAII: unmapped on every
//           path) -> VIDIOC_QBUF all -> VIDIOC_STREAMON.
// dequeue(): poll(POLLIN) with the remaining timeout, then VIDIOC_DQBUF; EINTR is retried
//           (bounded), EAGAIN after a wake-up waits again until the deadline. The kernel's answer
//           is distrusted: an index we did not queue is an I/O error, V4L2_BUF_FLAG_ERROR and a
//           bytesused smaller than the image (or larger than the buffer) are kCorrupt, and the
//           buffer is given back at once.
// Sequence: the buffer's 32-bit counter is unwrapped to 64 bits and re-based so the stream's
//           first frame is 0. Across restart() the counter continues from the last frame plus
//           the number of nominal frame periods elapsed, so lost time shows as a gap.
// States:   closed -> streaming (start) -> closed (stop); restart() keeps the buffers mapped.
#include <string>
#include <vector>

#include "firmware/drivers/clock.h"
#include "firmware/drivers/error_text.h"
#include "firmware/drivers/frame_source.h"
#include "firmware/drivers/v4l2_api.h"

namespace brdf::fw {

struct V4l2Config {
  std::string device = "/dev/video0";
  std::uint32_t width = 384;
  std::uint32_t height = 103;
  std::uint32_t fourcc = 0x20363159;          // V4L2_PIX_FMT_Y16, 'Y16 '
  std::uint32_t buffer_count = 8;             // requested from REQBUFS
  std::uint32_t min_buffers = 3;              // fewer granted is refused (kNoMemory)
  std::int64_t frame_period_ns = 10'000'000;  // nominal line period (100 lines/s)
  int max_eintr_retries = 16;
};

class V4l2FrameSource final : public FrameSource {
 public:
  V4l2FrameSource(V4l2Api& api, Clock& clock, V4l2Config config);
  ~V4l2FrameSource() override;
  V4l2FrameSource(const V4l2FrameSource&) = delete;
  V4l2FrameSource& operator=(const V4l2FrameSource&) = delete;

  Status start() override;
  void stop() noexcept override;
  Status restart() override;
  Status dequeue(std::chrono::milliseconds timeout, Frame& frame) override;
  Status requeue(const Frame& frame) override;
  const FrameFormat& format() const override { return format_; }
  const char* last_error() const override { return error_.c_str(); }

  bool streaming() const { return state_ == State::kStreaming; }
  std::uint32_t buffers_granted() const { return static_cast<std::uint32_t>(buffers_.size()); }
  // Frames whose 32-bit counter went backwards without a restart (the driver reset it).
  std::uint64_t sequence_resets() const { return sequence_resets_; }

 private:
  enum class State { kClosed, kStreaming };

  // One mmap'ed buffer; unmapped by its destructor.
  class Mapping {
   public:
    Mapping(V4l2Api* api, void* address, std::size_t length)
        : api_(api), address_(address), length_(length) {}
    Mapping(Mapping&& o) noexcept : api_(o.api_), address_(o.address_), length_(o.length_) {
      o.address_ = nullptr;
    }
    Mapping& operator=(Mapping&&) = delete;
    Mapping(const Mapping&) = delete;
    ~Mapping() {
      if (address_ != nullptr) api_->munmap(address_, length_);
    }
    void* address() const { return address_; }
    std::size_t length() const { return length_; }

   private:
    V4l2Api* api_;
    void* address_;
    std::size_t length_;
  };

  int xioctl(unsigned long request, void* arg);
  Status fail(Status status, const char* operation, int err);
  Status queue_buffer(std::uint32_t index);
  Status queue_all();
  Status stream(bool on);
  void release() noexcept;
  std::uint64_t next_sequence(std::uint32_t raw, std::int64_t timestamp_ns);

  V4l2Api& api_;
  Clock& clock_;
  V4l2Config config_;
  State state_ = State::kClosed;
  int fd_ = -1;
  FrameFormat format_{};
  std::vector<Mapping> buffers_;
  std::vector<bool> queued_;  // ownership: true while the kernel holds the buffer
  ErrorText error_;

  bool have_sequence_ = false;  // a frame has been seen since the last start()
  bool continue_after_restart_ = false;
  std::uint32_t last_raw_sequence_ = 0;
  std::uint64_t last_sequence_ = 0;
  std::int64_t last_timestamp_ns_ = 0;
  std::uint64_t sequence_resets_ = 0;
};

}  // namespace brdf::fw
