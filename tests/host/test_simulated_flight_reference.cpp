// The board's simulated flight (firmware/app/simulation.h: the real pipeline on the fake
// drivers, `brdf-sensor --simulate`) against the double-precision reference chain
// (lut/bake/reference.h), outside firmware/ (which links only the table runtime).
//
// The simulator renders its frames from the table itself (the kernel's own solar and
// emissivity terms), so the pipeline's check "recovered temperature = the scene's temperature"
// cannot see an error of the table or the kernel: both sides share it. Here a sample of the
// flight's pixels (every 3rd line, every 4th pixel, both bands) is compared with the reference,
// which shares no code with the runtime, from the board's own products (radiance, geometry:
// the kernel's exact inputs; temperature):
//   rendering  the radiance product against eqs 2-3 forward by the reference at the scene's
//              true temperature and the pixel's geometry;
//   kernel     the temperature product against the reference's inversion of the radiance
//              product (what `brdf validate` does);
//   truth      the reference's inversion against the scene's true temperature.
// Tolerances: the table's declared budget (0.01 K) in temperature, plus one count of the
// simulated sensor's quantization (counts = round((L - offset) / gain)) expressed in kelvin,
// gain / (tau eps dB/dT); radiance differences are converted to kelvin by the same factor.
// Scene: tests/host/validation_scene.h (one flight over the rough metal, one over the grey
// Lambertian surface). Measured (160 band samples each): rendering and truth 1.3e-2 K on the
// metal (low emissivity: one count is of that order there), 3.1e-3 K on grey; kernel 1.4e-3 K
// and 1.9e-4 K. With the runtime's emissivities 0.2 % low (shared by the renderer and the
// kernel) the pipeline's own tests still pass and these fail (rendering 0.1 K, kernel 0.09 K).
//
// The sensor model's look vectors are also checked against a closed form for a level flight:
// pixel p of W with FOV F looks at the across-track angle a_p = atan((p + 0.5 - W/2) 2 tan(F/2)
// / W) (a pinhole whose outer pixel edges span F); with roll, pitch and yaw 0 (heading north)
// the view vector (towards the sensor) in east-north-up is (-sin a_p, 0, cos a_p); heading
// east (yaw 90 deg) it is (0, sin a_p, cos a_p); a roll r (right wing down) turns it to
// (-sin(a_p - r), 0, cos(a_p - r)). Tolerance 1e-15 per component (rounding of the rotations).
// The ephemeris is compared with NREL SPA and ERFA elsewhere (tests/firmware/host,
// tests/physics/test_sun_position.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "firmware/app/simulation.h"
#include "firmware/geometry/sensor_model.h"
#include "host/cube_io.h"
#include "host/flight_inputs.h"
#include "lut/bake/reference.h"
#include "lut/io/csv.h"
#include "lut/physics/geometry.h"
#include "tests/host/host_test_util.h"
#include "tests/host/validation_scene.h"

namespace brdf::host {
namespace {

constexpr std::uint32_t kLines = 30, kPixels = 32;
constexpr double kPiHere = 3.14159265358979323846;

struct Worst {
  double render_K = 0, kernel_K = 0, truth_K = 0;
  int samples = 0;
};

// Flies the simulated flight over `material` and compares the sample with the reference.
Worst compare_flight(const std::string& material, std::size_t m) {
  const testing::ValidationScene& vs = testing::validation_scene();
  const std::string d = testing::temp_dir();
  fw::SimulationConfig c;
  c.lines = kLines;
  c.sensor.pixels = kPixels;
  c.sensor.fov_deg = 40.0;
  fw::SimulatedFlight flight(c, vs.lut_path, d, material);
  EXPECT_TRUE(flight.ok()) << flight.error();
  if (!flight.ok()) return {};
  fw::PipelineConfig pc;
  pc.threaded = false;
  const fw::PipelineResult r = flight.run(pc);
  EXPECT_EQ(r.status, fw::Status::kOk) << r.message;
  const std::string p = d + "/sim_0000";

  const bake::Reference ref(vs.scene);
  CubeReader radiance(p + "_radiance.hdr");
  CubeReader temperature(p + "_temperature.hdr");
  AuxRaster geometry(p + "_geometry.hdr", kPixels, kLines, "geometry");
  EXPECT_EQ(radiance.lines(), kLines);
  const std::size_t nb = radiance.bands();
  EXPECT_EQ(nb, 2u);
  // The frame each written line came from (its sequence number: the scene's time index).
  const io::CsvTable csv = io::read_csv(p + "_lines.csv");
  const std::size_t kind = csv.require("kind"), seq = csv.require("sequence");
  std::vector<std::uint64_t> frame_of_line;
  for (std::size_t row = 0; row < csv.rows.size(); ++row)
    if (csv.rows[row][kind] == "line")
      frame_of_line.push_back(static_cast<std::uint64_t>(csv.number(row, seq)));
  EXPECT_EQ(frame_of_line.size(), kLines);

  const fw::SimulatedResponse& resp = flight.response();
  Worst w;
  std::vector<float> lp(kPixels * nb), tk(kPixels * nb);
  std::vector<double> geo;
  for (std::size_t l = 0; l < kLines && l < frame_of_line.size(); l += 3) {
    radiance.read_lines(l, 1, lp);
    temperature.read_lines(l, 1, tk);
    geometry.read_lines(l, 1, geo);
    for (std::uint32_t x = 1; x < kPixels; x += 4) {
      const phys::Vec3 wi{geo[6 * x], geo[6 * x + 1], geo[6 * x + 2]};
      const phys::Vec3 ws{geo[6 * x + 3], geo[6 * x + 4], geo[6 * x + 5]};
      const phys::ScatterGeometry g = phys::make_scatter_geometry(wi, ws);
      const double theta_s = std::atan2(g.sin_theta_s, g.cos_theta_s);
      const double t_true = flight.scene().surface_temperature(frame_of_line[l], x);
      for (std::size_t b = 0; b < nb; ++b) {
        const double ls = ref.solar(m, b, g);
        const double rho = ref.rho_h(m, b, theta_s);
        const double eps = 1.0 - rho;
        const double tau = ref.band(b).tau;
        // One count, in kelvin at this pixel and band.
        const double count_K = static_cast<double>(resp.gain[b * kPixels + x]) /
                               (tau * eps * ref.band_radiance_dT(b, t_true));
        const double tol = vs.scene.budget_bt_K + count_K;
        const double l_board = static_cast<double>(lp[x * nb + b]);
        const double l_ref = ref.forward(b, ls, rho, t_true);
        const double render_K = (l_board - l_ref) / (tau * eps * ref.band_radiance_dT(b, t_true));
        const bake::Reference::Inverse inv = ref.invert(b, l_board, ls, rho, wi.z);
        const double kernel_K = static_cast<double>(tk[x * nb + b]) - inv.temperature_K;
        const double truth_K = inv.temperature_K - t_true;
        EXPECT_LE(std::abs(render_K), tol)
            << material << " line " << l << " pixel " << x << " band " << b << ": radiance "
            << l_board << ", reference " << l_ref;
        EXPECT_LE(std::abs(kernel_K), vs.scene.budget_bt_K)
            << material << " line " << l << " pixel " << x << " band " << b << ": board "
            << tk[x * nb + b] << " K, reference " << inv.temperature_K << " K";
        EXPECT_LE(std::abs(truth_K), tol)
            << material << " line " << l << " pixel " << x << " band " << b << ": reference "
            << inv.temperature_K << " K, scene " << t_true << " K";
        w.render_K = std::max(w.render_K, std::abs(render_K));
        w.kernel_K = std::max(w.kernel_K, std::abs(kernel_K));
        w.truth_K = std::max(w.truth_K, std::abs(truth_K));
        ++w.samples;
      }
    }
  }
  std::printf("[ measured ] %s: %d samples; rendering %.2e K, kernel %.2e K, truth %.2e K\n",
              material.c_str(), w.samples, w.render_K, w.kernel_K, w.truth_K);
  return w;
}

TEST(SimulatedFlightReference, RoughMetalPixelsAgreeWithTheReferenceChain) {
  const Worst w = compare_flight("rough-metal", 2);
  EXPECT_EQ(w.samples, 10 * 8 * 2);
}

TEST(SimulatedFlightReference, LambertianPixelsAgreeWithTheReferenceChain) {
  const Worst w = compare_flight("grey", 1);
  EXPECT_EQ(w.samples, 10 * 8 * 2);
}

// ---- the sensor model's look vectors, level flight ----

double pixel_angle_rad(std::uint32_t p, std::uint32_t width, double fov_deg) {
  const double half = std::tan(fov_deg * kPiHere / 360.0);
  return std::atan((p + 0.5 - width / 2.0) * 2.0 * half / width);
}

void expect_views(const fw::SensorModel& s, const fw::Attitude& a, double fov_deg,
                  const std::function<fw::Vec3d(double)>& expected) {
  std::vector<double> ws(3 * s.pixels());
  s.view_vectors(a, ws.data());
  for (std::uint32_t p = 0; p < s.pixels(); ++p) {
    const double ap = pixel_angle_rad(p, s.pixels(), fov_deg);
    EXPECT_NEAR(s.across_track_deg(p), ap * 180.0 / kPiHere, 1e-12) << p;
    const fw::Vec3d e = expected(ap);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(ws[3 * p + k], e[static_cast<std::size_t>(k)], 1e-15)
          << "pixel " << p << " " << k;
  }
}

TEST(SensorModelClosedForm, LevelFlightLookVectorsAreThePinholeAngles) {
  fw::SensorModelConfig c;
  c.pixels = 37;  // odd: the centre pixel looks straight down
  c.fov_deg = 33.0;
  const fw::SensorModel s(c);
  // Heading north.
  expect_views(s, {0, 0, 0}, c.fov_deg, [](double a) {
    return fw::Vec3d{-std::sin(a), 0.0, std::cos(a)};
  });
  // Heading east: the right wing points south.
  expect_views(s, {0, 0, 90}, c.fov_deg, [](double a) {
    return fw::Vec3d{0.0, std::sin(a), std::cos(a)};
  });
  // Rolled 3 deg, right wing down: every pixel's angle shifts by the roll.
  const double r = 3.0 * kPiHere / 180.0;
  expect_views(s, {3.0, 0, 0}, c.fov_deg, [r](double a) {
    return fw::Vec3d{-std::sin(a - r), 0.0, std::cos(a - r)};
  });
}

}  // namespace
}  // namespace brdf::host
