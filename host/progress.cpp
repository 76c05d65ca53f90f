#include "host/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace brdf::host {

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

Progress::Progress(std::string label, std::uint64_t total, double unit_samples, bool enabled)
    : label_(std::move(label)),
      total_(total),
      unit_samples_(unit_samples),
      enabled_(enabled),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::Progress(std::string label, std::uint64_t total, double unit_samples)
    : Progress(std::move(label), total, unit_samples, ::isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() { finish(); }

void Progress::advance(std::uint64_t units) {
  done_.fetch_add(units, std::memory_order_relaxed);
  if (enabled_) draw(false);
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (enabled_) std::fputs("\r\033[K", stderr);
}

std::string Progress::format(const std::string& label, std::uint64_t done, std::uint64_t total,
                             double unit_samples, double elapsed_s, int width) {
  const double f =
      total > 0 ? std::min(1.0, static_cast<double>(done) / static_cast<double>(total)) : 1.0;
  const int filled = static_cast<int>(std::lround(f * width));
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(width - filled), '.');
  const double rate = elapsed_s > 0 ? static_cast<double>(done) * unit_samples / elapsed_s : 0.0;
  char eta[32] = "--:--:--";
  if (done > 0 && elapsed_s > 0) {
    const double left_s =
        elapsed_s * static_cast<double>(total - std::min(done, total)) / static_cast<double>(done);
    const long s = std::lround(left_s);
    std::snprintf(eta, sizeof eta, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s [%s] %3.0f%%  %llu/%llu lines  %.1f M samples/s  ETA %s",
                label.c_str(), bar.c_str(), 100.0 * f, static_cast<unsigned long long>(done),
                static_cast<unsigned long long>(total), rate * 1e-6, eta);
  return buf;
}

void Progress::draw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || finished_) return;
  if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::string text =
      format(label_, done_.load(std::memory_order_relaxed), total_, unit_samples_, elapsed);
  std::fprintf(stderr, "\r%s\033[K", text.c_str());
  std::fflush(stderr);
}

}  // namespace brdf::host
