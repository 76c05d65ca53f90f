// `brdf scene`: Table 2.1 and the eqs 2-3 columns for a scene file.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "tests/tools/tool_runner.h"

namespace brdf::testing {
namespace {

std::vector<double> row_numbers(const std::string& text, const std::string& label) {
  std::istringstream in(text.substr(text.find(label) + label.size()));
  std::vector<double> v(3);
  in >> v[0] >> v[1] >> v[2];
  return v;
}

TEST(CliScene, Table21MatchesTheSeedToOneInTheFourthDecimal) {
  Scratch s("scene_t21");
  const ToolResult r = s.run("scene --table-2-1");
  ASSERT_EQ(r.status, 0) << r.err;
  // Seed Table 2.1 (rho_d = 0.1, 0.5, 0.9)
  const std::vector<std::pair<std::string, std::vector<double>>> seed = {
      {"L_S/L_P", {0.0018, 0.0128, 0.0392}},
      {"L_e/L_P", {0.9659, 0.7588, 0.2590}},
      {"L_d/L_P", {0.0323, 0.2284, 0.7017}}};
  for (const auto& [label, expect] : seed) {
    const auto got = row_numbers(r.out, label);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], expect[k], 1.00001e-4) << label << " " << k;
  }
}

TEST(CliScene, LambertianSceneColumnsAddUpAndMatchTable21) {
  Scratch s("scene_lambert");
  s.write("lam.toml", "model = \"lambertian\"\nrho_d = 0.5\n");
  s.write("s.toml", "material = \"lam.toml\"\ntransmission = 1\n");
  s.write("g.csv", "wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg\n8,45,0,10,180\n");
  const ToolResult r = s.run("scene --scene s.toml --geometry g.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream in(r.out.substr(r.out.find("8,45,0,10,180,") + 14));
  std::vector<double> v;
  std::string f;
  while (std::getline(in, f, ',')) v.push_back(std::stod(f));
  ASSERT_EQ(v.size(), 6u);
  EXPECT_NEAR(v[0] + v[1] + v[2] + v[3], v[4], 1e-12 * v[4]);
  EXPECT_NEAR(v[0] / v[4], 0.0128, 1e-4);  // Table 2.1, rho_d = 0.5
  EXPECT_GT(v[5], 250.0);
  EXPECT_LT(v[5], 300.0);
}

TEST(CliScene, UnknownAndOutOfRangeKeysAreRefused) {
  Scratch s("scene_bad");
  s.write("lam.toml", "model = \"lambertian\"\n");
  s.write("g.csv", "wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg\n8,45,0,10,180\n");
  s.write("a.toml", "material = \"lam.toml\"\nT_sky_K = 200\n");
  ToolResult r = s.run("scene --scene a.toml --geometry g.csv");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "brdf scene: a.toml:2: unknown key 'T_sky_K' (allowed: material, T_sun_K, "
            "T_object_K, T_atm_K, transmission, path_radiance, sun_radius_m, "
            "sun_distance_m)\n");
  s.write("b.toml", "material = \"lam.toml\"\ntransmission = 1.2\n");
  r = s.run("scene --scene b.toml --geometry g.csv");
  EXPECT_EQ(r.err, "brdf scene: b.toml:2: 'transmission' = 1.2 must be in [0, 1]\n");
  s.write("c.toml", "[material]\nmodel = \"lambertian\"\nrho_d = 2\n");
  r = s.run("scene --scene c.toml --geometry g.csv");
  EXPECT_EQ(r.err,
            "brdf scene: c.toml [material]: model 'lambertian': parameter 'rho_d' = 2 is "
            "outside its range [0, 1] (diffuse reflectance (DHR), 1)\n");
}

}  // namespace
}  // namespace brdf::testing
