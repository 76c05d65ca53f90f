#pragma once
// FileIo: the file operations of the recording (drivers/envi_sink.h), behind a small interface
// so that the same sink code runs on the kernel (PosixFileIo) and on FakeFileIo
// (drivers/fake_file_io.h), which models a power cut (everything not made durable is lost) and
// injects failures. Each call keeps its system call's contract: a result >= 0 on success, -1
// with errno set on failure.
//
// Durability, as POSIX and Linux give it and as the fake models it:
//  * write/pwrite land in the page cache; only fdatasync(fd) makes a file's data durable;
//  * a new name (open O_CREAT, rename) is durable only once its directory is fsync'ed
//    (fsync_dir);
//  * a failed fdatasync means the data written since the last good one may be gone (Linux
//    drops the dirty pages of a failed write-back and reports the error once).
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace brdf::fw {

struct SpaceInfo {
  std::uint64_t free_bytes = 0;   // available to an unprivileged writer (f_bavail)
  std::uint64_t total_bytes = 0;  // size of the file system
};

class FileIo {
 public:
  virtual ~FileIo() = default;
  virtual int open(const char* path, int flags, mode_t mode) = 0;
  virtual int close(int fd) = 0;
  virtual ssize_t write(int fd, const void* data, std::size_t bytes) = 0;
  virtual ssize_t pwrite(int fd, const void* data, std::size_t bytes, off_t offset) = 0;
  virtual ssize_t pread(int fd, void* data, std::size_t bytes, off_t offset) = 0;
  virtual int fdatasync(int fd) = 0;
  virtual int ftruncate(int fd, off_t length) = 0;
  // Size of an open file in bytes (fstat st_size).
  virtual off_t size(int fd) = 0;
  virtual int rename(const char* from, const char* to) = 0;
  // Makes the names in `directory` durable (open O_DIRECTORY + fsync).
  virtual int fsync_dir(const char* directory) = 0;
  virtual int statvfs(const char* path, SpaceInfo& info) = 0;
  virtual int mkdir(const char* path, mode_t mode) = 0;
  // The names (not paths) in `directory`, "." and ".." excluded. Allocates: not for the hot path.
  virtual int list(const char* directory, std::vector<std::string>& names) = 0;
};

// The kernel's calls (open(2), pwrite(2), fdatasync(2), rename(2), statvfs(3) ...).
class PosixFileIo final : public FileIo {
 public:
  int open(const char* path, int flags, mode_t mode) override;
  int close(int fd) override;
  ssize_t write(int fd, const void* data, std::size_t bytes) override;
  ssize_t pwrite(int fd, const void* data, std::size_t bytes, off_t offset) override;
  ssize_t pread(int fd, void* data, std::size_t bytes, off_t offset) override;
  int fdatasync(int fd) override;
  int ftruncate(int fd, off_t length) override;
  off_t size(int fd) override;
  int rename(const char* from, const char* to) override;
  int fsync_dir(const char* directory) override;
  int statvfs(const char* path, SpaceInfo& info) override;
  int mkdir(const char* path, mode_t mode) override;
  int list(const char* directory, std::vector<std::string>& names) override;
};

// The process's one PosixFileIo.
FileIo& posix_file_io();

}  // namespace brdf::fw
