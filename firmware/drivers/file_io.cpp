#include "firmware/drivers/file_io.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

namespace brdf::fw {

int PosixFileIo::open(const char* path, int flags, mode_t mode) {
  return ::open(path, flags | O_CLOEXEC, mode);
}

int PosixFileIo::close(int fd) { return ::close(fd); }

ssize_t PosixFileIo::write(int fd, const void* data, std::size_t bytes) {
  return ::write(fd, data, bytes);
}

ssize_t PosixFileIo::pwrite(int fd, const void* data, std::size_t bytes, off_t offset) {
  return ::pwrite(fd, data, bytes, offset);
}

ssize_t PosixFileIo::pread(int fd, void* data, std::size_t bytes, off_t offset) {
  return ::pread(fd, data, bytes, offset);
}

int PosixFileIo::fdatasync(int fd) { return ::fdatasync(fd); }

int PosixFileIo::ftruncate(int fd, off_t length) { return ::ftruncate(fd, length); }

off_t PosixFileIo::size(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) < 0) return -1;
  return st.st_size;
}

int PosixFileIo::rename(const char* from, const char* to) { return std::rename(from, to); }

int PosixFileIo::fsync_dir(const char* directory) {
  const int fd = ::open(directory, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return -1;
  const int r = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  errno = err;
  return r;
}

int PosixFileIo::statvfs(const char* path, SpaceInfo& info) {
  struct statvfs s {};
  if (::statvfs(path, &s) < 0) return -1;
  info.free_bytes = static_cast<std::uint64_t>(s.f_bavail) * s.f_frsize;
  info.total_bytes = static_cast<std::uint64_t>(s.f_blocks) * s.f_frsize;
  return 0;
}

int PosixFileIo::mkdir(const char* path, mode_t mode) { return ::mkdir(path, mode); }

int PosixFileIo::list(const char* directory, std::vector<std::string>& names) {
  DIR* d = ::opendir(directory);
  if (d == nullptr) return -1;
  names.clear();
  while (const dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n != "." && n != "..") names.push_back(n);
  }
  ::closedir(d);
  return 0;
}

FileIo& posix_file_io() {
  static PosixFileIo io;
  return io;
}

}  // namespace brdf::fw
