#pragma once
// Shared pieces of the fuzz harnesses (tests/fuzz/feed_*.h). Each feed function takes raw bytes,
// runs one parser of outside input on them and returns whether the input was accepted or
// rejected with the parser's documented error (phys::InputError, lut::FormatError, a kCorrupt
// status). Anything else escapes: another exception type, a sanitizer report, a broken
// property of an accepted input (property_failed aborts). The libFuzzer targets
// (tests/fuzz/fuzz_*.cpp) and the regression suite (tests/fuzz_regressions) call the same feeds.
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

namespace brdf::fuzz {

enum class Outcome { kAccepted, kRejected };

using Bytes = std::span<const std::uint8_t>;

inline std::string as_text(Bytes data) {
  return std::string(reinterpret_cast<const char*>(data.data()), data.size());
}

// Files that fuzzed inputs may name (model files, an nk table, an ENVI header), so that paths in
// a scene or model file resolve to something real: tests/fuzz/data.
inline std::string data_dir() { return std::string(BRDF_SOURCE_DIR) + "/tests/fuzz/data"; }

// An accepted input broke a documented property: a bug, reported like a crash.
[[noreturn]] inline void property_failed(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "fuzz property failed: %s%s%s\n", what, detail.empty() ? "" : ": ",
               detail.c_str());
  std::abort();
}

// An anonymous in-memory file (memfd) reachable by path (/proc/self/fd/N), for readers that take
// only a path: no disk traffic and nothing left behind, whatever the input.
class MemFile {
 public:
  MemFile() : fd_(::memfd_create("brdf-fuzz", MFD_CLOEXEC)) {
    if (fd_ < 0) {
      std::perror("memfd_create");
      std::abort();
    }
  }
  ~MemFile() { ::close(fd_); }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;

  // Replaces the contents.
  void assign(Bytes data) {
    if (::ftruncate(fd_, 0) != 0) fail("ftruncate");
    std::size_t done = 0;
    while (done < data.size()) {
      const ssize_t n =
          ::pwrite(fd_, data.data() + done, data.size() - done, static_cast<off_t>(done));
      if (n <= 0) fail("pwrite");
      done += static_cast<std::size_t>(n);
    }
  }
  std::vector<std::uint8_t> contents() const {
    std::vector<std::uint8_t> out;
    std::uint8_t buf[65536];
    off_t at = 0;
    for (;;) {
      const ssize_t n = ::pread(fd_, buf, sizeof buf, at);
      if (n < 0) fail("pread");
      if (n == 0) break;
      out.insert(out.end(), buf, buf + n);
      at += n;
    }
    return out;
  }
  std::string path() const { return "/proc/self/fd/" + std::to_string(fd_); }

 private:
  [[noreturn]] static void fail(const char* what) {
    std::perror(what);
    std::abort();
  }
  int fd_;
};

}  // namespace brdf::fuzz
