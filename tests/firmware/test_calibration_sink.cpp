// Radiometric calibration (two-point from blackbody views), the inverse brightness table used
// on board, the ENVI writer (headers, rotation, markers) and the small pipeline utilities.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <thread>

#include "firmware/drivers/envi_sink.h"
#include "firmware/pipeline/bounded_queue.h"
#include "firmware/pipeline/calibration.h"
#include "firmware/pipeline/health.h"
#include "firmware/pipeline/lut_holder.h"
#include "firmware/pipeline/pixel_flags.h"
#include "lut/format/errors.h"
#include "tests/firmware/firmware_fixture.h"

namespace brdf::fw {
namespace {

using namespace brdf::fw::fwtest;
using ::testing::HasSubstr;

TEST(Calibration, TwoPointRecoversGainAndOffset) {
  // A linear detector C = (L - o) / g viewing references at L_cold and L_hot: the two-point
  // formulas give g and o back to float rounding (relative 1e-6).
  const std::uint32_t w = 5, nb = 3;
  std::vector<float> cold(w * nb), hot(w * nb);
  const std::vector<double> lc = {4.0, 6.0, 8.0}, lh = {9.0, 12.0, 15.0};
  auto g = [](std::uint32_t b, std::uint32_t x) { return 2e-4 * (1 + 0.1 * b + 0.01 * x); };
  auto o = [](std::uint32_t b, std::uint32_t x) { return -0.2 - 0.01 * b - 0.003 * x; };
  for (std::uint32_t b = 0; b < nb; ++b)
    for (std::uint32_t x = 0; x < w; ++x) {
      cold[b * w + x] = static_cast<float>((lc[b] - o(b, x)) / g(b, x));
      hot[b * w + x] = static_cast<float>((lh[b] - o(b, x)) / g(b, x));
    }
  hot[1 * w + 2] = cold[1 * w + 2] + 10.0f;  // a weak element: below the 50-count floor
  cold[2 * w + 4] = 65535.0f;                // a saturated view
  const Calibration c = Calibration::from_two_views(w, nb, cold, hot, lc, lh);
  EXPECT_EQ(c.bad_count(), 2u);
  EXPECT_TRUE(c.bad(1, 2));
  EXPECT_TRUE(c.bad(2, 4));
  for (std::uint32_t b = 0; b < nb; ++b)
    for (std::uint32_t x = 0; x < w; ++x) {
      if (c.bad(b, x)) continue;
      EXPECT_NEAR(c.gain(b, x), g(b, x), 1e-6 * g(b, x));
      EXPECT_NEAR(c.offset(b, x), o(b, x), 2e-6 * std::abs(lh[b]));
    }
}

TEST(Calibration, MasksSaturatedCountsAndBadElements) {
  const std::uint32_t w = 4, nb = 2;
  const Calibration c(w, nb, std::vector<float>(w * nb, 0.5f), std::vector<float>(w * nb, 1.0f),
                      {0, 0, 1, 0, 0, 0, 0, 0});
  const std::uint16_t counts[] = {10, 0xFFFF, 10, 20, 0, 1, 2, 0xFFFF};
  float rad[8];
  std::uint32_t flags[4] = {0, 0, 0, 0};
  CalibrationStats stats;
  c.apply(counts, rad, flags, stats);
  EXPECT_EQ(rad[0], 6.0f);
  EXPECT_EQ(rad[1], std::numeric_limits<float>::max());  // saturated: at/above every L_sat
  EXPECT_TRUE(std::isnan(rad[2]));                       // bad element
  EXPECT_EQ(rad[3], 11.0f);
  EXPECT_EQ(rad[7], std::numeric_limits<float>::max());
  EXPECT_EQ(flags[0], 0u);
  EXPECT_EQ(flags[1], kFwSaturatedCounts);
  EXPECT_EQ(flags[2], kFwBadPixel);
  EXPECT_EQ(flags[3], kFwSaturatedCounts);
  EXPECT_EQ(stats.saturated_samples, 2u);
  EXPECT_EQ(stats.bad_samples, 1u);
  // A non-finite coefficient makes the element bad at construction.
  const Calibration n(1, 1, {std::numeric_limits<float>::infinity()}, {0.0f}, {0});
  EXPECT_EQ(n.bad_count(), 1u);
  EXPECT_THROW(Calibration(2, 2, {1.0f}, {1.0f}, {0}), std::invalid_argument);
}

TEST(Calibration, FileRoundTripAndRefusal) {
  TempDir dir;
  const Calibration c(3, 2, {1, 2, 3, 4, 5, 6}, {0.5f, 0, 0, 0, 0, -1}, {0, 1, 0, 0, 0, 0});
  c.write(dir.file("c.cal"));
  const Calibration r = Calibration::read(dir.file("c.cal"));
  EXPECT_EQ(r.pixels(), 3u);
  EXPECT_EQ(r.bands(), 2u);
  EXPECT_EQ(r.gain(1, 2), 6.0f);
  EXPECT_EQ(r.offset(1, 2), -1.0f);
  EXPECT_TRUE(r.bad(0, 1));
  std::vector<char> bytes = read_raw<char>(dir.file("c.cal"));
  bytes[bytes.size() - 3] ^= 0x10;
  std::ofstream(dir.file("bad.cal"), std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_THROW(Calibration::read(dir.file("bad.cal")), lut::FormatError);
}

TEST(LutSupport, RadianceForTemperatureInvertsTheKernelsBrightnessTable) {
  TempDir dir;
  LutHolder holder(LutRequirements{});
  std::string message;
  ASSERT_TRUE(holder.load(write_table(dir, 12), message)) << message;
  const LoadedLut& lut = *holder.current();
  // brightness_temperature(radiance_for_temperature(T)) == T to float rounding of the radiance
  // (relative 6e-8, i.e. < 1e-4 K at these temperatures).
  for (std::uint32_t b = 0; b < 12; ++b) {
    for (double t = 160; t < 440; t += 7.3) {
      const double l = radiance_for_temperature(lut.table, b, t);
      ASSERT_TRUE(std::isfinite(l)) << b << " " << t;
      const float back = lut.corrector->brightness_temperature(b, static_cast<float>(l));
      EXPECT_NEAR(back, t, 1e-4) << b << " " << t;
      // and Planck itself (the table's nodes are eq. 5 at the band centre): 0.01 K
      EXPECT_NEAR(l, planck_ld(lut.table.center_um[b], t),
                  planck_ld(lut.table.center_um[b], t) * 2e-4);
    }
  }
  EXPECT_TRUE(std::isnan(radiance_for_temperature(lut.table, 0, 100.0)));
  EXPECT_TRUE(std::isnan(radiance_for_temperature(lut.table, 0, 500.0)));
  EXPECT_TRUE(std::isnan(radiance_for_temperature(lut.table, 99, 300.0)));
}

TEST(LutHolder, RefusesATableThatDoesNotFitTheSensor) {
  TempDir dir;
  const std::string eight = write_table(dir, 8, "eight.lut");
  const std::string twelve = write_table(dir, 12, "twelve.lut");
  LutHolder holder(LutRequirements{8, {}, 1e-3, "metal"});
  std::string message;
  ASSERT_TRUE(holder.load(eight, message)) << message;
  EXPECT_EQ(holder.current()->material, 1u);
  EXPECT_FALSE(holder.load(twelve, message));
  EXPECT_THAT(message, HasSubstr("twelve.lut has 12 bands, the sensor 8"));
  EXPECT_FALSE(holder.load(dir.file("absent.lut"), message));
  EXPECT_THAT(message, HasSubstr("previous one stays in use"));
  EXPECT_EQ(holder.generation(), 1u);
  EXPECT_EQ(holder.rejected(), 2u);
  LutHolder wrong(LutRequirements{8, {}, 1e-3, "gold"});
  EXPECT_FALSE(wrong.load(eight, message));
  EXPECT_THAT(message, HasSubstr("no material 'gold'"));
  std::vector<double> centres = make_table(8).center_um;
  centres[3] += 0.01;
  LutHolder shifted(LutRequirements{8, centres, 1e-3, "0"});
  EXPECT_FALSE(shifted.load(eight, message));
  EXPECT_THAT(message, HasSubstr("band 3 is centred at"));
}

TEST(LutHolder, FreesARetiredTableOnlyAfterTheWorkerMovedOn) {
  TempDir dir;
  const std::string path = write_table(dir, 4);
  LutHolder holder(LutRequirements{});
  std::string message;
  ASSERT_TRUE(holder.load(path, message));
  const LoadedLut* first = holder.acquire();
  ASSERT_TRUE(holder.load(path, message));
  // The worker still holds generation 1: its table must stay readable.
  EXPECT_EQ(first->generation, 1u);
  EXPECT_EQ(first->table.bands(), 4u);
  const LoadedLut* second = holder.acquire();
  EXPECT_EQ(second->generation, 2u);
  ASSERT_TRUE(holder.load(path, message));
  EXPECT_EQ(holder.swaps(), 2u);
  EXPECT_EQ(holder.acquire()->generation, 3u);
}

SinkLayout layout(std::uint32_t samples, std::uint32_t bands) {
  SinkLayout l;
  l.samples = samples;
  for (std::uint32_t b = 0; b < bands; ++b) {
    l.wavelength_um.push_back(8.0 + b);
    l.fwhm_um.push_back(0.1);
  }
  ProductSpec t;
  t.name = "temperature";
  t.description = "test";
  t.units = "K";
  t.type = EnviType::kF32;
  t.bands = bands;
  t.spectral = true;
  ProductSpec m;
  m.name = "mask";
  m.description = "test mask";
  m.units = "1";
  m.type = EnviType::kU8;
  m.bands = 1;
  m.band_names = {"mask"};
  l.products = {t, m};
  return l;
}

TEST(EnviSink, WritesBilWithHeadersAndRotatesByLines) {
  TempDir dir;
  EnviSinkConfig cfg;
  cfg.directory = dir.path();
  cfg.prefix = "t";
  cfg.max_lines_per_file = 4;
  EnviSink sink(cfg);
  ASSERT_EQ(sink.open(layout(3, 2)), Status::kOk) << sink.last_error();
  std::vector<float> temp(6);
  std::vector<std::uint8_t> mask(3);
  for (std::uint64_t k = 0; k < 10; ++k) {
    if (k == 6) {
      ASSERT_EQ(sink.write_marker({MarkerKind::kGap, 100, 104, 5, kGapDriverDrop, 0}), Status::kOk);
    }
    for (int i = 0; i < 6; ++i) temp[i] = static_cast<float>(k * 10 + i);
    mask[0] = static_cast<std::uint8_t>(k);
    LineRecord r;
    r.sequence = k < 6 ? k : k + 99;
    r.t_utc_s = 1000.0 + static_cast<double>(k) * 0.01;
    const void* data[] = {temp.data(), mask.data()};
    ASSERT_EQ(sink.write_line(r, data), Status::kOk) << sink.last_error();
  }
  ASSERT_EQ(sink.close(), Status::kOk);
  ASSERT_EQ(sink.file_sets().size(), 3u);  // 4 + 4 + 2 lines
  EXPECT_EQ(sink.lines_written(), 10u);
  const auto h1 = read_envi_header(dir.file("t_0001_temperature.hdr"));
  EXPECT_EQ(h1.at("lines"), "4");
  EXPECT_EQ(h1.at("samples"), "3");
  EXPECT_EQ(h1.at("bands"), "2");
  EXPECT_EQ(h1.at("byte order"), "0");
  EXPECT_EQ(h1.count("frame sequence"), 0u);  // per-line lists: in the lines CSV only
  EXPECT_EQ(h1.at("gaps"), "100-104");
  EXPECT_EQ(h1.at("gap count"), "1");
  EXPECT_EQ(h1.at("lines csv"), "t_0001_lines.csv");
  EXPECT_EQ(h1.at("gap lines"), "5");
  EXPECT_EQ(h1.at("wavelength"), "8.000000,9.000000");
  EXPECT_EQ(h1.at("band names"), "temperature 8.0000 um,temperature 9.0000 um");
  const auto m2 = read_envi_header(dir.file("t_0002_mask.hdr"));
  EXPECT_EQ(m2.at("lines"), "2");
  EXPECT_EQ(m2.at("data type"), "1");
  EXPECT_EQ(m2.count("wavelength"), 0u);
  EXPECT_EQ(m2.at("band names"), "mask");
  // BIL: line k holds band 0 then band 1, three samples each; set 1 holds lines k = 4..7.
  const auto data = read_raw<float>(dir.file("t_0001_temperature.bil"));
  ASSERT_EQ(data.size(), 4u * 6u);
  EXPECT_EQ(data[0], 40.0f);
  EXPECT_EQ(data[5], 45.0f);
  EXPECT_EQ(data[23], 75.0f);  // line k = 7, band 1, sample 2
  const auto csv = read_lines(dir.file("t_0001_lines.csv"));
  ASSERT_EQ(csv.size(), 1u + 2u + 1u + 2u);
  EXPECT_THAT(csv[3], ::testing::StartsWith("gap,100,104,5,1,"));
  EXPECT_THAT(csv[4], ::testing::StartsWith("line,105,"));
}

TEST(EnviSink, RotatesBySizeAndByTimeAndRefusesBadLayouts) {
  TempDir dir;
  EnviSinkConfig cfg;
  cfg.directory = dir.path();
  cfg.prefix = "s";
  cfg.rotate_bytes = 3 * (3 * 2 * 4 + 3);  // three lines of both products
  cfg.rotate_seconds = 0.025;
  EnviSink sink(cfg);
  ASSERT_EQ(sink.open(layout(3, 2)), Status::kOk);
  std::vector<float> temp(6);
  std::vector<std::uint8_t> mask(3);
  const void* data[] = {temp.data(), mask.data()};
  const double times[] = {0.0, 0.01, 0.02, 0.03, 0.031, 0.032, 0.033, 1.0};
  for (std::uint64_t k = 0; k < 8; ++k) {
    LineRecord r;
    r.sequence = k;
    r.t_utc_s = times[k];
    ASSERT_EQ(sink.write_line(r, data), Status::kOk);
  }
  sink.close();
  std::vector<std::uint64_t> lines;
  for (const FileSetInfo& f : sink.file_sets()) lines.push_back(f.lines);
  // time (0.03 - 0.0 >= 0.025), size (3 lines), size, time.
  EXPECT_EQ(lines, (std::vector<std::uint64_t>{3, 3, 1, 1}));
  EnviSink bad(cfg);
  SinkLayout l = layout(3, 2);
  l.products[0].bands = 5;
  EXPECT_EQ(bad.open(l), Status::kInvalid);
  EXPECT_THAT(bad.last_error(),
              HasSubstr("spectral product 'temperature' has 5 bands, the sensor 2"));
  EXPECT_EQ(bad.write_line(LineRecord{}, data), Status::kStopped);
}

TEST(LatencyHistogram, PercentilesWithinOneBin) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.record(static_cast<std::int64_t>(i) * 1000);  // 1..1000 us
  LatencyHistogram::Snapshot s;
  h.snapshot(s);
  EXPECT_EQ(s.total, 1000u);
  // Nearest rank: p50 = 500 us, p99 = 990 us; one bin is 2.3 % wide, the centre within 1.2 %.
  EXPECT_NEAR(s.percentile_ms(0.5), 0.5, 0.5 * 0.024);
  EXPECT_NEAR(s.percentile_ms(0.99), 0.99, 0.99 * 0.024);
  LatencyHistogram::Snapshot empty;
  EXPECT_EQ(empty.percentile_ms(0.5), 0.0);
  h.record(5'000'000);
  LatencyHistogram::Snapshot t;
  h.snapshot(t);
  const LatencyHistogram::Snapshot d = t.since(s);
  EXPECT_EQ(d.total, 1u);
  EXPECT_NEAR(d.percentile_ms(0.5), 5.0, 5.0 * 0.024);
}

TEST(BoundedQueue, IsBoundedAndEveryWaitEnds) {
  BoundedQueue<int> q(2);
  EXPECT_TRUE(q.push(1, std::chrono::milliseconds(0)));
  EXPECT_TRUE(q.push(2, std::chrono::milliseconds(0)));
  EXPECT_FALSE(q.push(3, std::chrono::milliseconds(5)));  // full: the wait times out
  int v = 0;
  EXPECT_TRUE(q.pop(v, std::chrono::milliseconds(0)));
  EXPECT_EQ(v, 1);
  EXPECT_TRUE(q.pop(v, std::chrono::milliseconds(0)));
  EXPECT_EQ(v, 2);
  EXPECT_FALSE(q.pop(v, std::chrono::milliseconds(5)));
  EXPECT_EQ(q.high_water(), 2u);
  std::thread producer([&] {
    for (int i = 0; i < 1000; ++i) q.push(i, std::chrono::seconds(5));
  });
  long long sum = 0;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(q.pop(v, std::chrono::seconds(5)));
    EXPECT_EQ(v, i);  // FIFO
    sum += v;
  }
  producer.join();
  EXPECT_EQ(sum, 999LL * 1000 / 2);
}

}  // namespace
}  // namespace brdf::fw
