#pragma once
// Stand-ins for the file layer (drivers/file_io.h).
//
// FakeFileIo: an in-memory file system that keeps, for every file, what a write put in the page
// cache and what fdatasync made durable, and for every directory the names as they are and as
// the last fsync_dir left them. power_cut() throws away everything not durable, as the board
// losing power does: a file's data goes back to its last fdatasync, names created or renamed
// since their directory's last fsync vanish (a rename not yet durable is undone), and every
// descriptor is gone. Failures are injected per operation (fail()) with an errno, and
// cut_after(n) makes every call after the n-th mutating one fail with EIO (the instant the
// power goes; the test then calls power_cut()). A failed fdatasync drops the file's unsynced
// data, as Linux does with the dirty pages of a failed write-back. capacity_bytes bounds the
// total data (ENOSPC beyond it; statvfs reports what is left).
//
// ThrottledFileIo: forwards to another FileIo and holds its writes to a stated rate (a board's
// eMMC or USB disk), optionally stalling once for a stated time (a write stall), for the
// benchmark. Real time (it sleeps).
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "firmware/drivers/file_io.h"

namespace brdf::fw {

class FakeFileIo final : public FileIo {
 public:
  enum class Op : std::uint8_t {
    kOpen,
    kWrite,  // write and pwrite
    kFdatasync,
    kFtruncate,
    kRename,
    kFsyncDir,
    kStatvfs,
    kCount
  };

  FakeFileIo();

  // Calls of `op` numbered from 0 (each op its own count): calls [after, after + times) fail
  // with `err`.
  void fail(Op op, int err, std::uint64_t after = 0, int times = 1);
  // After `mutating_calls` more mutating calls (open with O_CREAT, write, pwrite, ftruncate,
  // rename), every call fails with EIO until power_cut().
  void cut_after(std::uint64_t mutating_calls);
  // Loses everything not durable; all descriptors are closed.
  void power_cut();
  void set_capacity(std::uint64_t bytes) { capacity_bytes_ = bytes; }

  // Inspection (by path): whether the name exists now, and the file's bytes now.
  bool exists(const std::string& path) const;
  std::vector<std::uint8_t> contents(const std::string& path) const;
  std::vector<std::string> paths() const;
  std::uint64_t calls(Op op) const { return calls_[static_cast<int>(op)]; }
  std::uint64_t mutating_calls() const { return mutating_; }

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

 private:
  struct Inode {
    std::vector<std::uint8_t> data;     // as the page cache holds it
    std::vector<std::uint8_t> durable;  // as the last fdatasync left it
  };
  struct Open {
    int inode = -1;
    off_t position = 0;
    bool append = false;
  };
  bool injected(Op op);
  bool powered_off();
  bool mutate();
  std::uint64_t used_bytes() const;
  static std::string dir_of(const std::string& path);

  mutable std::mutex mutex_;
  std::vector<Inode> inodes_;
  std::map<std::string, int> names_;          // path -> inode, now
  std::map<std::string, int> durable_names_;  // path -> inode, as the last fsync_dir left it
  std::map<std::string, bool> dirs_;          // directory -> durable
  std::map<int, Open> fds_;
  int next_fd_ = 100;
  struct Injection {
    int err = 0;
    std::uint64_t after = 0;
    int times = 0;
  };
  Injection injections_[static_cast<int>(Op::kCount)] = {};
  std::uint64_t calls_[static_cast<int>(Op::kCount)] = {};
  std::uint64_t mutating_ = 0;
  std::uint64_t cut_at_ = ~std::uint64_t{0};
  std::uint64_t capacity_bytes_ = ~std::uint64_t{0};
};

struct ThrottleConfig {
  double bytes_per_s = 0;    // sustained write rate (<= 0: unthrottled)
  double stall_at_s = -1;    // a write at or after this many seconds from the first write
  double stall_s = 0;        // ... waits this long first (once)
  bool stall_syncs = false;  // the stall hits the next fdatasync instead of a write
};

class ThrottledFileIo final : public FileIo {
 public:
  ThrottledFileIo(FileIo& inner, ThrottleConfig config) : inner_(inner), config_(config) {}

  int open(const char* path, int flags, mode_t mode) override {
    return inner_.open(path, flags, mode);
  }
  int close(int fd) override { return inner_.close(fd); }
  ssize_t write(int fd, const void* data, std::size_t bytes) override;
  ssize_t pwrite(int fd, const void* data, std::size_t bytes, off_t offset) override;
  ssize_t pread(int fd, void* data, std::size_t bytes, off_t offset) override {
    return inner_.pread(fd, data, bytes, offset);
  }
  int fdatasync(int fd) override;
  int ftruncate(int fd, off_t length) override { return inner_.ftruncate(fd, length); }
  off_t size(int fd) override { return inner_.size(fd); }
  int rename(const char* from, const char* to) override { return inner_.rename(from, to); }
  int fsync_dir(const char* directory) override { return inner_.fsync_dir(directory); }
  int statvfs(const char* path, SpaceInfo& info) override { return inner_.statvfs(path, info); }
  int mkdir(const char* path, mode_t mode) override { return inner_.mkdir(path, mode); }
  int list(const char* directory, std::vector<std::string>& names) override {
    return inner_.list(directory, names);
  }
  bool stalled() const { return stalled_; }

 private:
  void pace(std::size_t bytes);
  void maybe_stall(bool sync);
  FileIo& inner_;
  ThrottleConfig config_;
  bool started_ = false;
  bool stalled_ = false;
  std::chrono::steady_clock::time_point start_{};
  std::chrono::steady_clock::time_point next_free_{};  // when the disk is free again
};

}  // namespace brdf::fw
