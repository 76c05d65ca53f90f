// No allocation per line in the hot path (DESIGN.md section 6): a counting global operator new
// replaces the default one for this test binary, and the count is compared between two lines
// of a steady flight. Reference: the invariant itself; tolerance: zero allocations.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "firmware/app/simulation.h"
#include "tests/firmware/firmware_fixture.h"

namespace {
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

// The replacements below pair malloc with free throughout; GCC's -Wmismatched-new-delete sees
// the standard allocator's new/delete through inlining and warns about its own pairing.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
  return ::operator new(n, t);
}
void* operator new(std::size_t n, std::align_val_t a) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t align = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(align, (n + align - 1) / align * align)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return ::operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace brdf::fw {
namespace {

using namespace brdf::fw::fwtest;

std::uint64_t allocations_between_lines(bool threaded, const char* material) {
  TempDir dir;
  const std::string lut = write_table(dir, 16);
  TempDir out;
  SimulationConfig c;
  c.lines = 120;
  c.sensor.pixels = 96;
  SimulatedFlight flight(c, lut, out.path(), material);
  EXPECT_TRUE(flight.ok()) << flight.error();
  std::uint64_t at20 = 0, at100 = 0;
  PipelineConfig pc;
  pc.threaded = threaded;
  pc.before_line = [&](std::uint64_t seq) {
    if (seq == 20) at20 = g_allocations.load();
    if (seq == 100) at100 = g_allocations.load();
  };
  EXPECT_EQ(flight.run(pc).status, Status::kOk);
  EXPECT_EQ(flight.pipeline()->counters().lines_written.load(), 120u);
  EXPECT_GT(at20, 0u);
  return at100 - at20;
}

TEST(HotPath, NoAllocationPerLineOnOneThread) {
  EXPECT_EQ(allocations_between_lines(false, "paint"), 0u);
  EXPECT_EQ(allocations_between_lines(false, "metal"), 0u);
}

TEST(HotPath, NoAllocationPerLineInTheThreadedPipeline) {
  EXPECT_EQ(allocations_between_lines(true, "metal"), 0u);
}

TEST(HotPath, TheCounterSeesAllocations) {
  // The instrument itself: a vector's growth is seen.
  const std::uint64_t before = g_allocations.load();
  std::vector<int> v;
  v.reserve(100);
  EXPECT_EQ(g_allocations.load() - before, 1u);
}

}  // namespace
}  // namespace brdf::fw
