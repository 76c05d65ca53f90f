#include "firmware/drivers/v4l2_frame_source.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>

#include <cerrno>
#include <cmath>
#include <cstring>

namespace brdf::fw {

V4l2FrameSource::V4l2FrameSource(V4l2Api& api, Clock& clock, V4l2Config config)
    : api_(api), clock_(clock), config_(std::move(config)) {}

V4l2FrameSource::~V4l2FrameSource() { stop(); }

int V4l2FrameSource::xioctl(unsigned long request, void* arg) {
  int r = -1;
  for (int attempt = 0; attempt <= config_.max_eintr_retries; ++attempt) {
    r = api_.ioctl(fd_, request, arg);
    if (r >= 0 || errno != EINTR) return r;
  }
  return r;  // errno == EINTR: the retries are exhausted
}

Status V4l2FrameSource::fail(Status status, const char* operation, int err) {
  if (err != 0)
    error_.set("%s: %s: %s (errno %d)", config_.device.c_str(), operation, std::strerror(err), err);
  else
    error_.set("%s: %s", config_.device.c_str(), operation);
  return status;
}

Status V4l2FrameSource::start() {
  if (state_ == State::kStreaming) return Status::kOk;
  error_.clear();
  fd_ = api_.open(config_.device.c_str(), O_RDWR | O_NONBLOCK);
  if (fd_ < 0) {
    const int err = errno;
    return fail(status_from_errno(err), "open", err);
  }

  v4l2_capability cap{};
  if (xioctl(VIDIOC_QUERYCAP, &cap) < 0) {
    const int err = errno;
    release();
    // ENOTTY here means the node is not a V4L2 device at all.
    return fail(status_from_errno(err), "VIDIOC_QUERYCAP", err);
  }
  const std::uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    release();
    return fail(Status::kUnsupported, "not a single-planar streaming capture device", 0);
  }

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = config_.width;
  fmt.fmt.pix.height = config_.height;
  fmt.fmt.pix.pixelformat = config_.fourcc;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(VIDIOC_S_FMT, &fmt) < 0) {
    const int err = errno;
    release();
    return fail(status_from_errno(err), "VIDIOC_S_FMT", err);
  }
  // S_FMT may adjust anything it does not support: verify the reply, never assume.
  const v4l2_pix_format& pix = fmt.fmt.pix;
  if (pix.pixelformat != config_.fourcc || pix.width != config_.width ||
      pix.height != config_.height) {
    release();
    error_.set("%s: VIDIOC_S_FMT: driver set %ux%u fourcc 0x%08x, asked %ux%u fourcc 0x%08x",
               config_.device.c_str(), pix.width, pix.height, pix.pixelformat, config_.width,
               config_.height, config_.fourcc);
    return Status::kUnsupported;
  }
  if (pix.bytesperline < 2 * pix.width || pix.bytesperline % 2 != 0 ||
      pix.sizeimage < pix.bytesperline * pix.height) {
    release();
    error_.set("%s: VIDIOC_S_FMT: inconsistent bytesperline %u / sizeimage %u for %ux%u",
               config_.device.c_str(), pix.bytesperline, pix.sizeimage, pix.width, pix.height);
    return Status::kUnsupported;
  }
  format_ = {pix.width, pix.height, pix.pixelformat, pix.bytesperline, pix.sizeimage};

  v4l2_requestbuffers req{};
  req.count = config_.buffer_count;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(VIDIOC_REQBUFS, &req) < 0) {
    const int err = errno;
    release();
    return fail(status_from_errno(err), "VIDIOC_REQBUFS", err);
  }
  const std::uint32_t granted = req.count;
  if (granted < config_.min_buffers) {
    release();  // frees what was granted (REQBUFS 0)
    error_.set("%s: VIDIOC_REQBUFS granted %u buffers of %u asked, %u needed",
               config_.device.c_str(), granted, config_.buffer_count, config_.min_buffers);
    return Status::kNoMemory;
  }
  // The count is recorded before mapping so that release() frees the granted buffers even when
  // a QUERYBUF or mmap below fails.
  queued_.assign(granted, false);
  buffers_.reserve(granted);
  for (std::uint32_t i = 0; i < granted; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(VIDIOC_QUERYBUF, &buf) < 0) {
      const int err = errno;
      release();
      return fail(status_from_errno(err), "VIDIOC_QUERYBUF", err);
    }
    if (buf.length < format_.sizeimage) {
      release();
      error_.set("%s: VIDIOC_QUERYBUF: buffer %u holds %u bytes, the image needs %u",
                 config_.device.c_str(), i, buf.length, format_.sizeimage);
      return Status::kUnsupported;
    }
    void* p = api_.mmap(buf.length, fd_, static_cast<off_t>(buf.m.offset));
    if (p == nullptr) {
      const int err = errno;
      release();
      return fail(status_from_errno(err), "mmap", err);
    }
    buffers_.emplace_back(&api_, p, buf.length);
  }
  if (const Status s = queue_all(); s != Status::kOk) {
    release();
    return s;
  }
  if (const Status s = stream(true); s != Status::kOk) {
    release();
    return s;
  }
  state_ = State::kStreaming;
  have_sequence_ = false;
  continue_after_restart_ = false;
  return Status::kOk;
}

Status V4l2FrameSource::queue_buffer(std::uint32_t index) {
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.index = index;
  if (xioctl(VIDIOC_QBUF, &buf) < 0) {
    const int err = errno;
    return fail(status_from_errno(err), "VIDIOC_QBUF", err);
  }
  queued_[index] = true;
  return Status::kOk;
}

Status V4l2FrameSource::queue_all() {
  for (std::uint32_t i = 0; i < queued_.size(); ++i) {
    if (queued_[i]) continue;
    if (const Status s = queue_buffer(i); s != Status::kOk) return s;
  }
  return Status::kOk;
}

Status V4l2FrameSource::stream(bool on) {
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(on ? VIDIOC_STREAMON : VIDIOC_STREAMOFF, &type) < 0) {
    const int err = errno;
    return fail(status_from_errno(err), on ? "VIDIOC_STREAMON" : "VIDIOC_STREAMOFF", err);
  }
  // STREAMOFF returns every buffer to the application, dequeued or not.
  if (!on) queued_.assign(queued_.size(), false);
  return Status::kOk;
}

void V4l2FrameSource::release() noexcept {
  if (fd_ < 0) return;
  if (state_ == State::kStreaming) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(VIDIOC_STREAMOFF, &type);
  }
  buffers_.clear();  // munmap before REQBUFS 0: the kernel refuses to free mapped buffers
  if (!queued_.empty()) {
    v4l2_requestbuffers req{};
    req.count = 0;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    xioctl(VIDIOC_REQBUFS, &req);
  }
  queued_.clear();
  api_.close(fd_);
  fd_ = -1;
  state_ = State::kClosed;
}

void V4l2FrameSource::stop() noexcept { release(); }

Status V4l2FrameSource::restart() {
  if (state_ != State::kStreaming) return fail(Status::kStopped, "restart: not streaming", 0);
  if (const Status s = stream(false); s != Status::kOk) return s;
  if (const Status s = queue_all(); s != Status::kOk) return s;
  if (const Status s = stream(true); s != Status::kOk) return s;
  // Drivers restart their counter at STREAMON; carry ours across (next_sequence()).
  continue_after_restart_ = have_sequence_;
  return Status::kOk;
}

std::uint64_t V4l2FrameSource::next_sequence(std::uint32_t raw, std::int64_t timestamp_ns) {
  // Frames that fit in the elapsed time since `last`, at the nominal period (at least one).
  auto elapsed_frames = [&]() -> std::uint64_t {
    if (config_.frame_period_ns <= 0 || timestamp_ns <= last_timestamp_ns_) return 1;
    const double n = std::round(static_cast<double>(timestamp_ns - last_timestamp_ns_) /
                                static_cast<double>(config_.frame_period_ns));
    return n < 1.0 ? 1 : static_cast<std::uint64_t>(n);
  };
  std::uint64_t seq = 0;
  if (!have_sequence_) {
    seq = 0;  // re-based: the stream's first frame is 0
  } else if (continue_after_restart_) {
    seq = last_sequence_ + elapsed_frames();
    continue_after_restart_ = false;
  } else {
    const std::uint32_t step = raw - last_raw_sequence_;  // modulo 2^32: unwraps the counter
    if (step > 0x8000'0000u) {
      // The counter went backwards without a restart: the driver reset it.
      ++sequence_resets_;
      seq = last_sequence_ + elapsed_frames();
    } else {
      seq = last_sequence_ + step;
    }
  }
  have_sequence_ = true;
  last_raw_sequence_ = raw;
  last_sequence_ = seq;
  last_timestamp_ns_ = timestamp_ns;
  return seq;
}

Status V4l2FrameSource::dequeue(std::chrono::milliseconds timeout, Frame& frame) {
  if (state_ != State::kStreaming) return fail(Status::kStopped, "dequeue: not streaming", 0);
  const std::int64_t deadline =
      clock_.monotonic_ns() + static_cast<std::int64_t>(timeout.count()) * kNsPerMillisecond;
  int interrupted = 0;
  for (;;) {
    const std::int64_t left_ns = deadline - clock_.monotonic_ns();
    const int left_ms =
        left_ns <= 0 ? 0 : static_cast<int>((left_ns + kNsPerMillisecond - 1) / kNsPerMillisecond);
    short revents = 0;
    const int r = api_.poll(fd_, POLLIN, left_ms, &revents);
    if (r < 0) {
      const int err = errno;
      if (err == EINTR && ++interrupted <= config_.max_eintr_retries) continue;
      return fail(status_from_errno(err), "poll", err);
    }
    if (r == 0) return Status::kTimeout;
    if (!(revents & POLLIN)) {
      if (revents & POLLHUP) return fail(Status::kNoDevice, "poll: POLLHUP (device gone)", 0);
      // vb2 reports POLLERR when the queue is in error or holds no buffer to fill.
      return fail(Status::kIoError, "poll: POLLERR (queue error or no buffer queued)", 0);
    }

    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(VIDIOC_DQBUF, &buf) < 0) {
      const int err = errno;
      if (err == EAGAIN) {
        if (clock_.monotonic_ns() >= deadline) return Status::kTimeout;
        continue;  // woken without a filled buffer: wait for the rest of the timeout
      }
      return fail(status_from_errno(err), "VIDIOC_DQBUF", err);
    }
    if (buf.index >= queued_.size() || !queued_[buf.index]) {
      error_.set("%s: VIDIOC_DQBUF returned buffer %u, which is not queued (%zu buffers)",
                 config_.device.c_str(), buf.index, queued_.size());
      return Status::kIoError;
    }
    queued_[buf.index] = false;

    std::int64_t ts = 0;
    const bool driver_stamp =
        (buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    if (driver_stamp)
      ts = static_cast<std::int64_t>(buf.timestamp.tv_sec) * kNsPerSecond +
           static_cast<std::int64_t>(buf.timestamp.tv_usec) * 1000;
    else
      ts = clock_.monotonic_ns();  // a driver without monotonic stamps: stamp on arrival

    frame = Frame{};
    frame.sequence = next_sequence(buf.sequence, ts);
    frame.timestamp_ns = ts;
    frame.timestamp_from_driver = driver_stamp;
    frame.timestamp_soe =
        (buf.flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
    frame.bytesused = buf.bytesused;
    frame.buffer_index = static_cast<int>(buf.index);

    const std::uint32_t needed = format_.bytesperline * (format_.height - 1) + 2 * format_.width;
    const bool error_flag = (buf.flags & V4L2_BUF_FLAG_ERROR) != 0;
    const bool bad_size = buf.bytesused < needed || buf.bytesused > buffers_[buf.index].length();
    if (error_flag || bad_size) {
      const std::uint32_t index = buf.index;
      if (error_flag)
        error_.set("%s: buffer %u, frame %llu: V4L2_BUF_FLAG_ERROR", config_.device.c_str(), index,
                   static_cast<unsigned long long>(frame.sequence));
      else
        error_.set("%s: buffer %u, frame %llu: bytesused %u, image needs %u, buffer holds %zu",
                   config_.device.c_str(), index, static_cast<unsigned long long>(frame.sequence),
                   buf.bytesused, needed, buffers_[index].length());
      frame.buffer_index = -1;
      char saved[ErrorText::kCapacity];
      std::memcpy(saved, error_.c_str(), sizeof saved);
      if (const Status s = queue_buffer(index); s != Status::kOk) return s;
      error_.set("%s", saved);
      return Status::kCorrupt;
    }
    frame.pixels = static_cast<const std::uint16_t*>(buffers_[buf.index].address());
    frame.width = format_.width;
    frame.height = format_.height;
    frame.stride_px = format_.bytesperline / 2;
    return Status::kOk;
  }
}

Status V4l2FrameSource::requeue(const Frame& frame) {
  if (state_ != State::kStreaming) return fail(Status::kStopped, "requeue: not streaming", 0);
  if (frame.buffer_index < 0 || static_cast<std::size_t>(frame.buffer_index) >= queued_.size() ||
      queued_[static_cast<std::size_t>(frame.buffer_index)]) {
    error_.set("%s: requeue of buffer %d, which the application does not hold",
               config_.device.c_str(), frame.buffer_index);
    return Status::kInvalid;
  }
  return queue_buffer(static_cast<std::uint32_t>(frame.buffer_index));
}

}  // namespace brdf::fw
