// MERL binary BRDF files: index mapping, scale factors, file round trip, and a fit through a file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "lut/fit/fitter.h"
#include "lut/fit/merl.h"
#include "lut/fit/synth.h"
#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"

namespace brdf::fit {
namespace {

using phys::kPi;
using phys::Vec3;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const phys::InputError& e) { return e.what(); }
  return "(no error)";
}

// Reference: MERL's BRDFRead.cpp quantization (theta_h sqrt-mapped, theta_d linear, phi_d folded
// into [0, pi)), applied to Rusinkiewicz angles computed here independently from the half-vector
// frame t = (cos th cos ph, cos th sin ph, -sin th), b = (-sin ph, cos ph, 0), h:
// theta_d = angle(w_i, h), phi_d = atan2(w_i.b, w_i.t). Random directions, fixed seed.
TEST(Merl, IndexFollowsMerlQuantizationOfRusinkiewiczAngles) {
  RandomStream rng(7);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 wi = phys::direction_from_angles(std::acos(rng.uniform()), 2 * kPi * rng.uniform());
    const Vec3 ws = phys::direction_from_angles(std::acos(rng.uniform()), 2 * kPi * rng.uniform());
    const Vec3 h = phys::normalized(wi + ws);
    const double th = std::acos(std::min(1.0, h.z)), ph = std::atan2(h.y, h.x);
    const Vec3 t{std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), -std::sin(th)};
    const Vec3 b{-std::sin(ph), std::cos(ph), 0.0};
    const double td = std::acos(std::min(1.0, dot(wi, h)));
    double pd = std::atan2(dot(wi, b), dot(wi, t));
    if (pd < 0) pd += kPi;
    const MerlIndex got = merl_index(wi, ws);
    EXPECT_EQ(got.theta_h, std::min(89, static_cast<int>(std::sqrt(th / (kPi / 2)) * 90))) << k;
    EXPECT_EQ(got.theta_d, std::min(89, static_cast<int>(td / (kPi / 2) * 90))) << k;
    EXPECT_EQ(got.phi_d, std::min(179, static_cast<int>(pd / kPi * 180))) << k;
    // Offset layout: phi_d fastest, then theta_d, then theta_h.
    EXPECT_EQ(merl_offset(got),
              size_t(got.phi_d) + 180u * (size_t(got.theta_d) + 90u * size_t(got.theta_h)));
  }
  // Exact specular: theta_h = 0 is bin 0; theta_d = theta_i.
  const MerlIndex spec =
      merl_index(phys::direction_from_deg(31.5, 0), phys::direction_from_deg(31.5, 180));
  EXPECT_EQ(spec.theta_h, 0);
  EXPECT_EQ(spec.theta_d, 31);
}

TEST(Merl, BinCentresMapBackToTheirBins) {
  const std::array<int, 3> small = {9, 10, 20};
  for (int i = 0; i < small[0]; ++i)
    for (int j = 0; j < small[1]; ++j)
      for (int k = 0; k < small[2]; ++k) {
        const auto d = merl_bin_directions({i, j, k}, small);
        // Directions below the horizon (not measurable) still map back: the mapping is pure
        // geometry.
        const MerlIndex b = merl_index(d[0], d[1], small);
        EXPECT_EQ(b.theta_h, i);
        EXPECT_EQ(b.theta_d, j);
        EXPECT_EQ(b.phi_d, k);
      }
  for (int i = 0; i < 90; i += 7)
    for (int j = 0; j < 90; j += 11)
      for (int k = 0; k < 180; k += 13) {
        const MerlIndex b =
            merl_index(merl_bin_directions({i, j, k})[0], merl_bin_directions({i, j, k})[1]);
        EXPECT_EQ(merl_offset(b), merl_offset({i, j, k}));
      }
}

TEST(Merl, ChannelScaleFactorsAndMissingSamples) {
  MerlBrdf b;
  b.dims = {4, 4, 8};
  b.stored.assign(3 * b.channel_size(), 1500.0);
  const Vec3 wi = phys::direction_from_deg(20, 0), ws = phys::direction_from_deg(30, 180);
  // MERL: red 1/1500, green 1.15/1500, blue 1.66/1500.
  EXPECT_DOUBLE_EQ(merl_lookup(b, merl_channel("red"), wi, ws), 1.0);
  EXPECT_DOUBLE_EQ(merl_lookup(b, merl_channel("green"), wi, ws), 1.15);
  EXPECT_DOUBLE_EQ(merl_lookup(b, merl_channel("blue"), wi, ws), 1.66);
  b.stored[merl_offset(merl_index(wi, ws, b.dims), b.dims)] = -1.0;  // not measured
  EXPECT_TRUE(std::isnan(merl_lookup(b, 0, wi, ws)));
  EXPECT_EQ(error_of([] { (void)merl_channel("alpha"); }),
            "MERL channel 'alpha' is not one of: red, green, blue");
}

TEST(Merl, FileRoundTripIsExactAndDamagedFilesAreRefused) {
  const auto dir = std::filesystem::temp_directory_path() / "brdf_fit_merl_io";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "m.binary").string();
  MerlBrdf b;
  b.dims = {6, 5, 10};
  for (size_t i = 0; i < 3 * b.channel_size(); ++i)
    b.stored.push_back(static_cast<double>(i) / 7.0 - 3.0);
  write_merl_binary(b, path);
  EXPECT_EQ(std::filesystem::file_size(path), 12u + 8u * 900u);
  const MerlBrdf back = read_merl_binary(path);
  EXPECT_EQ(back.dims, b.dims);
  EXPECT_EQ(back.stored, b.stored);
  // Truncated by one value.
  std::filesystem::resize_file(path, 12u + 8u * 899u);
  EXPECT_EQ(
      error_of([&] { (void)read_merl_binary(path); }),
      path + ": MERL file is 7204 bytes; dimensions 6 x 5 x 10 x 3 channels need 7212 (truncated)");
  // A corrupt header.
  {
    std::ofstream f(path, std::ios::binary);
    const int dims[3] = {90, -90, 180};
    f.write(reinterpret_cast<const char*>(dims), sizeof dims);
  }
  EXPECT_EQ(
      error_of([&] { (void)read_merl_binary(path); }),
      path + ": MERL header dimension 1 = -90 is not in 1..4096 (MERL files are 90 x 90 x 180)");
  EXPECT_EQ(error_of([&] { (void)read_merl_binary((dir / "none.binary").string()); }),
            (dir / "none.binary").string() + ": cannot open MERL file");
  std::filesystem::remove_all(dir);
}

// A MERL-format file written from a Cook-Torrance model (eq 72, the seed's Fig 41 fit of MERL
// nickel with n = 2.1, kappa = 3.8 fixed), read back and fitted in-plane at theta_i = 20, 40,
// 60 deg. Reference: the parameters the file was made from. Tolerance 1% relative (measured: 0.25%): the
// nearest-bin lookup returns the model at the bin centre, not at the queried direction (a 30 x
// 30 x 60 grid has theta_d bins of 3 deg).
TEST(Merl, FitThroughAMerlFileRecoversTheModel) {
  phys::ModelSpec truth;
  truth.model = "cook-torrance";
  truth.params = {{"rho_s", 0.2}, {"m", 0.3}, {"rho_d", 0.05}, {"n", 2.1}, {"kappa", 3.8}};
  const auto model = phys::make_model(truth);
  MerlBrdf b;
  b.dims = {30, 30, 60};
  b.stored.assign(3 * b.channel_size(), -1.0);
  for (int i = 0; i < b.dims[0]; ++i)
    for (int j = 0; j < b.dims[1]; ++j)
      for (int k = 0; k < b.dims[2]; ++k) {
        const auto d = merl_bin_directions({i, j, k}, b.dims);
        if (d[0].z <= 0.0 || d[1].z <= 0.0) continue;  // below the horizon: not measured
        const double f = model->eval(phys::make_scatter_geometry(d[0], d[1]), 0.65);
        b.stored[merl_offset({i, j, k}, b.dims)] = f / kMerlScale[0];
      }
  const auto dir = std::filesystem::temp_directory_path() / "brdf_fit_merl_fit";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "ct.binary").string();
  write_merl_binary(b, path);
  const auto samples =
      merl_in_plane_samples(read_merl_binary(path), 0, 0.65, {20, 40, 60}, 1.0, 80.0);
  std::filesystem::remove_all(dir);
  ASSERT_GT(samples.size(), 400u);

  phys::ModelSpec base;
  base.model = "cook-torrance";
  base.params = {{"n", 2.1}, {"kappa", 3.8}};
  FitOptions opt;
  opt.starts = 2;
  const FitResult r = fit_model(plan_fit(base, samples), samples, opt);
  EXPECT_NEAR(r.spec.params.at("rho_s"), 0.2, 0.01 * 0.2);
  EXPECT_NEAR(r.spec.params.at("m"), 0.3, 0.01 * 0.3);
  EXPECT_NEAR(r.spec.params.at("rho_d"), 0.05, 0.01 * 0.05);
  std::printf("MERL fit: rho_s %.5f m %.5f rho_d %.5f d_rms %.4f\n", r.spec.params.at("rho_s"),
              r.spec.params.at("m"), r.spec.params.at("rho_d"), r.total.rms_relative);
}

}  // namespace
}  // namespace brdf::fit
