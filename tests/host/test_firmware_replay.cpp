// The done-criterion of the host harness: a flight line recorded by the firmware's fake-driven
// run (firmware/app/simulation.h, the real pipeline code on the fake drivers) replays through
// host/replay.h to the firmware's own products bit for bit. Tolerance: exact (byte comparison).
//   1. with the firmware's radiance and geometry products (the board's exact kernel inputs);
//   2. from the products alone: the radiance product, the lines CSV (full-precision time,
//      position, attitude) and the sensor model the headers declare, no geometry product and
//      no sensor options; the sensor here is not the replay's default (FOV, boresight, flip),
//      so a replay that ignored the headers would differ;
//   3. from the raw counts and the calibration the firmware copies beside its products.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "firmware/app/simulation.h"
#include "host/flight_inputs.h"
#include "host/replay.h"
#include "lut/io/csv.h"
#include "tests/host/host_test_util.h"
#include "tests/lut/kernel_fixture.h"

namespace brdf::host {
namespace {

constexpr std::size_t kLines = 40, kPixels = 24;

// Runs the firmware's fake-driven flight into DIR/fw; returns the product prefix.
std::string fly(const std::string& d, const std::string& lut, const fw::SensorModelConfig& sensor) {
  const rt::testing::Fixture fx;
  rt::table_writer(fx.table).write(lut);
  fw::SimulationConfig c;
  c.lines = kLines;
  c.sensor = sensor;
  std::filesystem::create_directories(d + "/fw");
  fw::SimulatedFlight flight(c, lut, d + "/fw", "gloss");
  EXPECT_TRUE(flight.ok()) << flight.error();
  fw::PipelineConfig pc;
  pc.threaded = false;
  const fw::PipelineResult r = flight.run(pc);
  EXPECT_EQ(r.status, fw::Status::kOk) << r.message;
  return d + "/fw/sim_0000";
}

fw::SensorModelConfig unusual_sensor() {
  fw::SensorModelConfig s;
  s.pixels = kPixels;
  s.fov_deg = 36.7;
  s.boresight_roll_deg = 0.31;
  s.boresight_pitch_deg = -0.17;
  s.boresight_yaw_deg = 0.53;
  s.flip_across_track = true;
  return s;
}

void expect_identical_products(const std::string& ours, const std::string& fw_prefix) {
  for (const char* p :
       {"emission", "temperature", "glint", "lambertian_delta", "glint_mask", "flags"}) {
    const ProductComparison cmp =
        compare_products(ours + "_" + p + ".bil", fw_prefix + "_" + p + ".bil");
    const bool per_pixel = p == std::string("glint_mask") || p == std::string("flags");
    EXPECT_EQ(cmp.samples, per_pixel ? kLines * kPixels : kLines * kPixels * 3u) << p;
    EXPECT_EQ(cmp.differing, 0u) << p << ": " << cmp.first_difference;
  }
}

// The replay of the firmware's products `fwp` (PREFIX path) from the cube `product` (radiance or
// raw) and the lines CSV, with the table `lut`; no geometry raster unless the caller adds it.
ReplayInputs inputs_of(const std::string& fwp, const std::string& product, const std::string& lut) {
  ReplayInputs in;
  in.cube = fwp + "_" + product + ".hdr";
  in.nav = fwp + "_lines.csv";
  in.lut = lut;
  return in;
}

ReplayOptions options_into(const std::string& dir) {
  ReplayOptions o;
  o.out_dir = dir;
  o.prefix = "sim_0000";
  o.block_lines = 7;
  o.threads = 2;
  o.pictures = false;
  o.progress = false;
  return o;
}

TEST(FirmwareReplay, ProductsAgreeWithTheFirmwareBitForBit) {
  const std::string d = testing::temp_dir();
  fw::SensorModelConfig s;
  s.pixels = kPixels;
  s.fov_deg = 40.0;
  const std::string fwp = fly(d, d + "/t.lut", s);
  ReplayInputs in = inputs_of(fwp, "radiance", d + "/t.lut");
  in.geometry = fwp + "_geometry.hdr";
  const ReplayOptions o = options_into(d + "/re");
  const ReplayStats st = replay(in, o);
  EXPECT_EQ(st.lines, kLines);
  EXPECT_EQ(st.material_note, "material 'gloss' (the cube header's 'lut material')");
  EXPECT_EQ(st.geometry_note, "geometry raster " + fwp + "_geometry.bil");
  expect_identical_products(o.out_dir + "/sim_0000", fwp);
}

TEST(FirmwareReplay, FromTheProductsAloneTheHeadersSensorModelAndTheCsvRebuildTheGeometryExactly) {
  const std::string d = testing::temp_dir();
  const std::string fwp = fly(d, d + "/t.lut", unusual_sensor());

  // The header declares the board's sensor model, exactly.
  const EnviHeader h = read_envi_header(fwp + "_radiance.hdr");
  const std::optional<HeaderSensorModel> m = sensor_model_from_header(h);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->sensor.pixels, kPixels);
  EXPECT_EQ(m->sensor.fov_deg, 36.7);
  EXPECT_EQ(m->sensor.boresight_roll_deg, 0.31);
  EXPECT_EQ(m->sensor.boresight_pitch_deg, -0.17);
  EXPECT_EQ(m->sensor.boresight_yaw_deg, 0.53);
  EXPECT_TRUE(m->sensor.flip_across_track);
  EXPECT_EQ(m->sensor.slope_deg, 0.0);
  EXPECT_EQ(m->delta_t_s, -1.0);

  // The CSV's attitude reads back as the float the board computed with (no decimal rounding).
  const io::CsvTable csv = io::read_csv(fwp + "_lines.csv");
  const std::size_t kind = csv.require("kind"), roll = csv.require("roll_deg");
  std::size_t rows = 0;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    if (csv.rows[r][kind] != "line") continue;
    const double v = csv.number(r, roll);
    EXPECT_EQ(static_cast<double>(static_cast<float>(v)), v) << "row " << r;
    ++rows;
  }
  EXPECT_EQ(rows, kLines);

  // The w_i, w_s a replay computes from the CSV and the header equal the geometry product.
  {
    const std::vector<LineNav> nav =
        read_line_nav(fwp + "_lines.csv", kLines, h, fwp + "_radiance.bil");
    const NavGeometry g(m->sensor, m->delta_t_s);
    AuxRaster geo(fwp + "_geometry.hdr", kPixels, kLines, "geometry");
    std::vector<double> board, wi(3 * kPixels), ws(3 * kPixels);
    std::size_t differing = 0;
    for (std::size_t l = 0; l < kLines; ++l) {
      geo.read_lines(l, 1, board);
      g.line(nav[l], nullptr, wi.data(), ws.data());
      for (std::size_t x = 0; x < kPixels; ++x)
        for (std::size_t k = 0; k < 3; ++k)
          differing +=
              (board[6 * x + k] != wi[3 * x + k]) + (board[6 * x + 3 + k] != ws[3 * x + k]);
    }
    EXPECT_EQ(differing, 0u);
  }

  // Replay with no geometry product and no sensor options: identical products.
  ReplayInputs in = inputs_of(fwp, "radiance", d + "/t.lut");
  const ReplayOptions o = options_into(d + "/re");
  const ReplayStats st = replay(in, o);
  EXPECT_EQ(st.geometry_note.rfind("sensor model of the cube header (FOV 36.7 deg, boresight "
                                   "0.31/-0.17/0.53 deg, flipped,",
                                   0),
            0u)
      << st.geometry_note;
  EXPECT_TRUE(st.warnings.empty());
  expect_identical_products(o.out_dir + "/sim_0000", fwp);

  // Options given explicitly win over the header, and the difference is reported.
  in.sensor.fov_deg = 40.0;
  in.sensor_explicit = true;
  const ReplayStats st2 = replay(in, options_into(d + "/re2"));
  ASSERT_EQ(st2.warnings.size(), 1u);
  EXPECT_NE(st2.warnings[0].find("declares the sensor model FOV 36.7 deg"), std::string::npos)
      << st2.warnings[0];
  EXPECT_NE(st2.warnings[0].find("the options' differs and is used"), std::string::npos);
  EXPECT_NE(
      compare_products(d + "/re2/sim_0000_temperature.bil", fwp + "_temperature.bil").differing,
      0u);
}

TEST(FirmwareReplay, RawCountsWithTheCopiedCalibrationReplayToTheFirmwaresProducts) {
  const std::string d = testing::temp_dir();
  const std::string fwp = fly(d, d + "/t.lut", unusual_sensor());
  EXPECT_TRUE(std::filesystem::exists(d + "/fw/sim_calibration.cal"));
  EXPECT_EQ(calibration_from_header(read_envi_header(fwp + "_raw.hdr")),
            (std::filesystem::path(d + "/fw") / "sim_calibration.cal").string());
  ReplayInputs in = inputs_of(fwp, "raw", d + "/t.lut");
  const ReplayOptions o = options_into(d + "/re");
  const ReplayStats st = replay(in, o);
  EXPECT_EQ(st.calibration_note,
            "calibration " + d + "/fw/sim_calibration.cal (the cube header's 'calibration file')");
  expect_identical_products(o.out_dir + "/sim_0000", fwp);
}

}  // namespace
}  // namespace brdf::host
