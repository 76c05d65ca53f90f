#pragma once
// FrameSource: where push-broom lines come from. One frame is one line of the cube: `width`
// spatial pixels by `height` bands of 16-bit little-endian counts (V4L2_PIX_FMT_Y16 or the
// sensor's raw 16-bit format), row b holding band b (the BIL order of one line).
//
// Implementations: V4l2FrameSource (drivers/v4l2_frame_source.h) over the Linux V4L2 API or over
// FakeV4l2Device (drivers/fake_v4l2_device.h), which follows the kernel's buffer state machine
// and errno values and scripts drops, stalls, errors and short buffers.
#include <chrono>
#include <cstdint>

#include "firmware/drivers/status.h"

namespace brdf::fw {

struct FrameFormat {
  std::uint32_t width = 0;         // spatial pixels
  std::uint32_t height = 0;        // bands
  std::uint32_t fourcc = 0;        // V4L2 pixel format
  std::uint32_t bytesperline = 0;  // >= 2 * width (rows may be padded)
  std::uint32_t sizeimage = 0;     // >= bytesperline * height
};

// A dequeued frame. `pixels` stays valid until the frame is given back with requeue().
struct Frame {
  const std::uint16_t* pixels = nullptr;  // band b, pixel x at pixels[b * stride_px + x]
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t stride_px = 0;
  // The driver's frame counter, unwrapped to 64 bits and re-based so that the first frame of
  // the stream is 0. A jump means frames were lost before they reached us.
  std::uint64_t sequence = 0;
  std::int64_t timestamp_ns = 0;  // CLOCK_MONOTONIC, from the buffer
  // The driver stamped the buffer (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC); false: stamped on
  // arrival, which says nothing about when the frame was taken.
  bool timestamp_from_driver = true;
  // The stamp is the start of the exposure (V4L2_BUF_FLAG_TSTAMP_SRC_SOE); false: the end of
  // the frame (V4L2_BUF_FLAG_TSTAMP_SRC_EOF, the default).
  bool timestamp_soe = false;
  std::uint32_t bytesused = 0;
  int buffer_index = -1;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // Opens and configures the device and starts streaming.
  virtual Status start() = 0;
  // Stops streaming and releases every buffer and descriptor. Idempotent.
  virtual void stop() noexcept = 0;
  // Stops and starts the stream again (the dequeue watchdog's remedy for a stalled device).
  // Sequence numbers continue across the restart (see the implementation).
  virtual Status restart() = 0;

  // Waits at most `timeout` for the next frame.
  //  kOk        `frame` is valid until requeue(frame).
  //  kTimeout   nothing arrived in time.
  //  kCorrupt   a buffer arrived that cannot be used (error flag, short or oversized payload);
  //             frame.sequence identifies it, the buffer has already been given back.
  //  kIoError   the dequeue itself failed (EIO); the frame is lost.
  //  other      a device failure (kNoDevice when unplugged, kStopped when not streaming).
  virtual Status dequeue(std::chrono::milliseconds timeout, Frame& frame) = 0;
  // Gives the buffer of `frame` back to the device.
  virtual Status requeue(const Frame& frame) = 0;

  virtual const FrameFormat& format() const = 0;
  // The last error, with the operation and errno; empty when none.
  virtual const char* last_error() const = 0;
};

}  // namespace brdf::fw
