// No allocation per line in the hot path (DESIGN.md section 6): a counting global operator new
// replaces the default one for this test binary, and the count is compared between two lines
// of a steady flight. Reference: the invariant itself; tolerance: zero allocations.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include "firmware/app/simulation.h"
#include "lut/line/line_correction.h"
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

// The per-line correction alone (lut/line), in both layouts: its buffers are sized once by the
// constructor, so correcting lines allocates nothing.
TEST(HotPath, NoAllocationPerLineInTheLineCorrection) {
  const rt::CorrectionTable table = make_table(16);
  const rt::Corrector corrector(table);
  const std::size_t w = 40, nb = 16;
  std::vector<float> rad(w * nb, 8.0f), e(w * nb), t(w * nb), g(w * nb), d(w * nb);
  std::vector<double> wi(3 * w), ws(3 * w);
  for (std::size_t x = 0; x < w; ++x) {
    wi[3 * x + 2] = 0.9;
    wi[3 * x] = std::sqrt(1 - 0.81);
    ws[3 * x + 2] = 1.0;
  }
  std::vector<std::uint32_t> material(w, 1), flags(w, 0);
  line::LineCorrector lc(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(nb));
  for (const line::Layout layout :
       {line::Layout::kBandInterleaved, line::Layout::kPixelInterleaved}) {
    const line::LineInputs in{rad, layout, wi.data(), true, ws.data(), material, {}};
    const line::LineOutputs out{e, t, g, d, flags};
    lc.correct(corrector, static_cast<std::uint32_t>(w), in, out);
    const std::uint64_t before = g_allocations.load();
    for (int k = 0; k < 5; ++k) lc.correct(corrector, static_cast<std::uint32_t>(w), in, out);
    EXPECT_EQ(g_allocations.load() - before, 0u);
  }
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
