#include "firmware/drivers/status.h"

#include <cerrno>

namespace brdf::fw {

Status status_from_errno(int err) noexcept {
  switch (err) {
    case 0: return Status::kOk;
    case ETIMEDOUT: return Status::kTimeout;
    case EAGAIN: return Status::kWouldBlock;
#if EWOULDBLOCK != EAGAIN
    case EWOULDBLOCK: return Status::kWouldBlock;
#endif
    case EINTR: return Status::kInterrupted;
    case EIO:
    case EPROTO:
    case ENOSPC:
    case EFBIG:
    case EBADMSG:
    case EOVERFLOW: return Status::kIoError;
    case ENODEV:
    case ENXIO:
    case ENOENT:
    case ESHUTDOWN: return Status::kNoDevice;
    case EBUSY: return Status::kBusy;
    case EINVAL:
    case EBADF:
    case EFAULT:
    case ERANGE:
    case EDOM: return Status::kInvalid;
    case ENOMEM: return Status::kNoMemory;
    case EACCES:
    case EPERM:
    case EROFS: return Status::kPermission;
    case ENOTTY:
    case ENOSYS:
    case EOPNOTSUPP: return Status::kUnsupported;
#if ENOTSUP != EOPNOTSUPP
    case ENOTSUP: return Status::kUnsupported;
#endif
    case EPIPE:
    case ECONNRESET: return Status::kEndOfStream;
    default: return Status::kOther;
  }
}

const char* status_name(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kTimeout: return "timeout";
    case Status::kWouldBlock: return "would_block";
    case Status::kInterrupted: return "interrupted";
    case Status::kIoError: return "io_error";
    case Status::kNoDevice: return "no_device";
    case Status::kBusy: return "busy";
    case Status::kInvalid: return "invalid";
    case Status::kNoMemory: return "no_memory";
    case Status::kPermission: return "permission";
    case Status::kUnsupported: return "unsupported";
    case Status::kCorrupt: return "corrupt";
    case Status::kEndOfStream: return "end_of_stream";
    case Status::kStopped: return "stopped";
    case Status::kOther: return "other";
  }
  return "unknown";
}

}  // namespace brdf::fw
