#include "firmware/drivers/fake_file_io.h"

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <thread>

namespace brdf::fw {
namespace {

int fail_with(int err) {
  errno = err;
  return -1;
}

}  // namespace

FakeFileIo::FakeFileIo() { inodes_.reserve(64); }

void FakeFileIo::fail(Op op, int err, std::uint64_t after, int times) {
  std::lock_guard<std::mutex> lock(mutex_);
  injections_[static_cast<int>(op)] = {err, after, times};
}

void FakeFileIo::cut_after(std::uint64_t mutating_calls) {
  std::lock_guard<std::mutex> lock(mutex_);
  cut_at_ = mutating_ + mutating_calls;
}

void FakeFileIo::power_cut() {
  std::lock_guard<std::mutex> lock(mutex_);
  for (Inode& i : inodes_) i.data = i.durable;
  names_ = durable_names_;
  fds_.clear();
  cut_at_ = ~std::uint64_t{0};
}

bool FakeFileIo::injected(Op op) {
  const int k = static_cast<int>(op);
  const std::uint64_t n = calls_[k]++;
  const Injection& inj = injections_[k];
  if (inj.times > 0 && n >= inj.after && n < inj.after + static_cast<std::uint64_t>(inj.times)) {
    errno = inj.err;
    return true;
  }
  return false;
}

bool FakeFileIo::powered_off() { return mutating_ >= cut_at_; }

bool FakeFileIo::mutate() {
  if (powered_off()) return false;
  ++mutating_;
  return true;
}

std::uint64_t FakeFileIo::used_bytes() const {
  std::uint64_t n = 0;
  for (const auto& [path, inode] : names_)
    n += inodes_[static_cast<std::size_t>(inode)].data.size();
  return n;
}

std::string FakeFileIo::dir_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

bool FakeFileIo::exists(const std::string& path) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return names_.count(path) != 0;
}

std::vector<std::uint8_t> FakeFileIo::contents(const std::string& path) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = names_.find(path);
  if (it == names_.end()) return {};
  return inodes_[static_cast<std::size_t>(it->second)].data;
}

std::vector<std::string> FakeFileIo::paths() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [path, inode] : names_) out.push_back(path);
  return out;
}

int FakeFileIo::open(const char* path, int flags, mode_t /*mode*/) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (powered_off()) return fail_with(EIO);
  if (injected(Op::kOpen)) return -1;
  const std::string p = path;
  if (dirs_.count(dir_of(p)) == 0) return fail_with(ENOENT);
  auto it = names_.find(p);
  if (it != names_.end() && (flags & O_CREAT) && (flags & O_EXCL)) return fail_with(EEXIST);
  if (it == names_.end()) {
    if (!(flags & O_CREAT)) return fail_with(ENOENT);
    if (!mutate()) return fail_with(EIO);
    inodes_.push_back({});
    it = names_.emplace(p, static_cast<int>(inodes_.size() - 1)).first;
  }
  if (flags & O_TRUNC) {
    if (!mutate()) return fail_with(EIO);
    inodes_[static_cast<std::size_t>(it->second)].data.clear();
  }
  const int fd = next_fd_++;
  fds_[fd] = Open{it->second, 0, (flags & O_APPEND) != 0};
  return fd;
}

int FakeFileIo::close(int fd) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (fds_.erase(fd) == 0) return fail_with(EBADF);
  return 0;
}

ssize_t FakeFileIo::pwrite(int fd, const void* data, std::size_t bytes, off_t offset) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (powered_off()) return fail_with(EIO);
  const auto it = fds_.find(fd);
  if (it == fds_.end()) return fail_with(EBADF);
  if (injected(Op::kWrite)) return -1;
  if (!mutate()) return fail_with(EIO);
  std::vector<std::uint8_t>& d = inodes_[static_cast<std::size_t>(it->second.inode)].data;
  const std::size_t end = static_cast<std::size_t>(offset) + bytes;
  if (end > d.size() && used_bytes() + (end - d.size()) > capacity_bytes_) return fail_with(ENOSPC);
  if (end > d.size()) d.resize(end);
  std::memcpy(d.data() + offset, data, bytes);
  return static_cast<ssize_t>(bytes);
}

ssize_t FakeFileIo::write(int fd, const void* data, std::size_t bytes) {
  off_t at = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = fds_.find(fd);
    if (it == fds_.end()) return fail_with(EBADF);
    at = it->second.append
             ? static_cast<off_t>(inodes_[static_cast<std::size_t>(it->second.inode)].data.size())
             : it->second.position;
  }
  const ssize_t n = pwrite(fd, data, bytes, at);
  if (n > 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = fds_.find(fd);
    if (it != fds_.end()) it->second.position = at + n;
  }
  return n;
}

ssize_t FakeFileIo::pread(int fd, void* data, std::size_t bytes, off_t offset) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = fds_.find(fd);
  if (it == fds_.end()) return fail_with(EBADF);
  const std::vector<std::uint8_t>& d = inodes_[static_cast<std::size_t>(it->second.inode)].data;
  if (static_cast<std::size_t>(offset) >= d.size()) return 0;
  const std::size_t n = std::min(bytes, d.size() - static_cast<std::size_t>(offset));
  std::memcpy(data, d.data() + offset, n);
  return static_cast<ssize_t>(n);
}

int FakeFileIo::fdatasync(int fd) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (powered_off()) return fail_with(EIO);
  const auto it = fds_.find(fd);
  if (it == fds_.end()) return fail_with(EBADF);
  Inode& i = inodes_[static_cast<std::size_t>(it->second.inode)];
  if (injected(Op::kFdatasync)) {
    i.data = i.durable;  // the failed write-back's pages are gone
    return -1;
  }
  i.durable = i.data;
  return 0;
}

int FakeFileIo::ftruncate(int fd, off_t length) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (powered_off()) return fail_with(EIO);
  const auto it = fds_.find(fd);
  if (it == fds_.end()) return fail_with(EBADF);
  if (injected(Op::kFtruncate)) return -1;
  if (!mutate()) return fail_with(EIO);
  inodes_[static_cast<std::size_t>(it->second.inode)].data.resize(static_cast<std::size_t>(length));
  return 0;
}

off_t FakeFileIo::size(int fd) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = fds_.find(fd);
  if (it == fds_.end()) return fail_with(EBADF);
  return static_cast<off_t>(inodes_[static_cast<std::size_t>(it->second.inode)].data.size());
}

int FakeFileIo::rename(const char* from, const char* to) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (powered_off()) return fail_with(EIO);
  if (injected(Op::kRename)) return -1;
  const auto it = names_.find(from);
  if (it == names_.end()) return fail_with(ENOENT);
  if (!mutate()) return fail_with(EIO);
  const int inode = it->second;
  names_.erase(it);
  names_[to] = inode;
  return 0;
}

int FakeFileIo::fsync_dir(const char* directory) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (powered_off()) return fail_with(EIO);
  if (injected(Op::kFsyncDir)) return -1;
  const std::string dir = directory;
  if (dirs_.count(dir) == 0) return fail_with(ENOENT);
  for (auto it = durable_names_.begin(); it != durable_names_.end();)
    it = dir_of(it->first) == dir ? durable_names_.erase(it) : std::next(it);
  for (const auto& [path, inode] : names_)
    if (dir_of(path) == dir) durable_names_[path] = inode;
  return 0;
}

int FakeFileIo::statvfs(const char* /*path*/, SpaceInfo& info) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (injected(Op::kStatvfs)) return -1;
  const std::uint64_t used = used_bytes();
  info.total_bytes = capacity_bytes_;
  info.free_bytes = capacity_bytes_ > used ? capacity_bytes_ - used : 0;
  return 0;
}

int FakeFileIo::mkdir(const char* path, mode_t /*mode*/) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (dirs_.count(path) != 0) return fail_with(EEXIST);
  dirs_[path] = true;  // the directory itself is taken as durable
  return 0;
}

int FakeFileIo::list(const char* directory, std::vector<std::string>& names) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string dir = directory;
  if (dirs_.count(dir) == 0) return fail_with(ENOENT);
  names.clear();
  for (const auto& [path, inode] : names_)
    if (dir_of(path) == dir) names.push_back(path.substr(dir.size() + 1));
  return 0;
}

void ThrottledFileIo::pace(std::size_t bytes) {
  const auto now = std::chrono::steady_clock::now();
  if (!started_) {
    started_ = true;
    start_ = now;
    next_free_ = now;
  }
  if (config_.bytes_per_s <= 0) return;
  // The disk takes `bytes` after what it is still writing; the caller waits until it has.
  next_free_ = std::max(next_free_, now) +
               std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                   std::chrono::duration<double>(static_cast<double>(bytes) / config_.bytes_per_s));
  std::this_thread::sleep_until(next_free_);
}

void ThrottledFileIo::maybe_stall(bool sync) {
  if (stalled_ || config_.stall_at_s < 0 || !started_ || sync != config_.stall_syncs) return;
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (t < config_.stall_at_s) return;
  stalled_ = true;
  std::this_thread::sleep_for(std::chrono::duration<double>(config_.stall_s));
  next_free_ = std::max(next_free_, std::chrono::steady_clock::now());
}

ssize_t ThrottledFileIo::write(int fd, const void* data, std::size_t bytes) {
  pace(bytes);
  maybe_stall(false);
  return inner_.write(fd, data, bytes);
}

ssize_t ThrottledFileIo::pwrite(int fd, const void* data, std::size_t bytes, off_t offset) {
  pace(bytes);
  maybe_stall(false);
  return inner_.pwrite(fd, data, bytes, offset);
}

int ThrottledFileIo::fdatasync(int fd) {
  maybe_stall(true);
  return inner_.fdatasync(fd);
}

}  // namespace brdf::fw
