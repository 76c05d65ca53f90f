// `brdf eval` / `brdf dhr` / `brdf sunpos` as a user runs them: outputs and exact messages.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "lut/physics/constants.h"
#include "tests/tools/tool_runner.h"

namespace brdf::testing {
namespace {

const char* kHeader = "wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg\n";

TEST(CliEval, LambertianValueWith17DigitsAndEchoedColumns) {
  Scratch s("eval_lambert");
  s.write("m.toml", "model = \"lambertian\"\nrho_d = 0.3\n");
  s.write("g.csv", std::string(kHeader) + "10,30,0,30,180\n8.5,0,0,45,90\n");
  const ToolResult r = s.run("eval --model m.toml --geometry g.csv --out o.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string o = s.read("o.csv");
  EXPECT_EQ(o.substr(0, o.find('\n')),
            "wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg,brdf_per_sr");
  // 0.3/pi printed with 17 significant digits
  char expect[64];
  std::snprintf(expect, sizeof expect, "10,30,0,30,180,%.17g\n", 0.3 / phys::kPi);
  EXPECT_NE(o.find(expect), std::string::npos) << o;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(CliEval, GrazingRowsAreEmptyAndCountedInOneWarning) {
  Scratch s("eval_grazing");
  s.write("m.toml", "model = \"lambertian\"\n");
  s.write("g.csv", std::string(kHeader) + "10,90,0,30,180\n10,30,0,95,180\n10,30,0,30,180\n");
  const ToolResult r = s.run("eval --model m.toml --geometry g.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("10,90,0,30,180,\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("10,30,0,95,180,\n"), std::string::npos) << r.out;
  EXPECT_EQ(r.err,
            "brdf eval: warning: 2 row(s) with theta_i or theta_s >= 90 deg left empty (no "
            "surface reflection is defined there)\n");
}

TEST(CliEval, BadInputGetsOneLineNamingFileRowAndField) {
  Scratch s("eval_bad");
  s.write("m.toml", "model = \"lambertian\"\n");
  s.write("nan.csv", std::string(kHeader) + "10,30,0,30,180\n10,nan,0,30,180\n");
  ToolResult r = s.run("eval --model m.toml --geometry nan.csv");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "brdf eval: nan.csv:3: field 'theta_i_deg' is NaN\n");

  s.write("short.csv", std::string(kHeader) + "10,30,0,30\n");
  r = s.run("eval --model m.toml --geometry short.csv");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "brdf eval: short.csv:2: 4 fields, header has 5\n");

  s.write("neg.csv", std::string(kHeader) + "-10,30,0,30,180\n");
  r = s.run("eval --model m.toml --geometry neg.csv");
  EXPECT_EQ(r.err,
            "brdf eval: neg.csv:2: field 'wavelength_um' = -10 must be a positive "
            "wavelength in um\n");

  s.write("unknown.toml", "model = \"lambertion\"\n");
  r = s.run("eval --model unknown.toml --geometry neg.csv");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("brdf eval: unknown.toml: unknown model 'lambertion' (known: ", 0), 0u)
      << r.err;

  s.write("range.toml", "model = \"lambertian\"\nrho_d = 1.5\n");
  r = s.run("eval --model range.toml --geometry neg.csv");
  EXPECT_EQ(r.err,
            "brdf eval: range.toml: model 'lambertian': parameter 'rho_d' = 1.5 is "
            "outside its range [0, 1] (diffuse reflectance (DHR), 1)\n");

  r = s.run("eval --model m.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "brdf eval: missing required option --geometry (see --help)\n");
  r = s.run("eval --model m.toml --geometry g.csv --frobnicate");
  EXPECT_EQ(r.err, "brdf eval: unknown option --frobnicate (see --help)\n");
}

TEST(CliEval, HelpDocumentsConventionsAndEveryModel) {
  Scratch s("eval_help");
  const ToolResult r = s.run("eval --help");
  ASSERT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("phi_s = 180 deg"), std::string::npos);
  EXPECT_NE(r.out.find("n + i kappa"), std::string::npos);
  for (const char* m : {"lambertian", "cook-torrance", "sandford-robertson", "mbk", "microfacet"})
    EXPECT_NE(r.out.find(std::string("\n  ") + m + "  ("), std::string::npos) << m;
}

// The numbers of one output row (after the header), split at commas.
std::vector<double> row_numbers(const std::string& csv, int row) {
  std::istringstream in(csv);
  std::string line;
  for (int i = 0; i <= row; ++i) std::getline(in, line);
  std::vector<double> v;
  std::istringstream fields(line);
  for (std::string f; std::getline(fields, f, ',');) v.push_back(std::stod(f));
  return v;
}

// --mueller on a specular dielectric (n = 1.5, kappa = 0, no diffuse part): in the plane of
// incidence the s/p bases of both beams are the Fresnel s/p, so the matrix is that of a
// partial polarizer with retardance 0 or pi: m01/m00 = (R_s - R_p)/(R_s + R_p),
// m22/m00 = m33/m00 = 2 r_s r_p/(R_s + R_p) and every off-block element is zero. At Brewster's
// angle R_p = 0: a perfect s polarizer (m01 = m10 = m11 = m00, m22 = m33 = 0). Out of plane the
// matrix is full, m00 is the unpolarized BRDF and the degree of polarization of the scattered
// light for unpolarized illumination is at most 1.
TEST(CliEval, MuellerColumnsAreFresnelInPlaneAndPhysicalOutOfPlane) {
  Scratch s("eval_mueller");
  s.write("m.toml",
          "model = \"cook-torrance\"\nrho_s = 0.3\nm = 0.2\nrho_d = 0\nn = 1.5\nkappa = 0\n");
  const double brewster_deg = std::atan(1.5) * 180.0 / phys::kPi;
  char rows[256];
  std::snprintf(rows, sizeof rows, "10,%.17g,0,%.17g,180\n10,60,0,60,180\n10,30,0,50,120\n",
                brewster_deg, brewster_deg);
  s.write("g.csv", std::string(kHeader) + rows);
  const ToolResult r = s.run("eval --model m.toml --geometry g.csv --mueller");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')),
            "wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg,brdf_per_sr,"
            "m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,m30,m31,m32,m33");
  constexpr int kM = 6;  // column of m00
  auto m = [&](const std::vector<double>& v, int i, int j) { return v.at(kM + 4 * i + j); };

  const auto b = row_numbers(r.out, 1);
  ASSERT_EQ(b.size(), 22u);
  const double b00 = m(b, 0, 0);
  EXPECT_GT(b00, 0.0);
  EXPECT_NEAR(m(b, 0, 1) / b00, 1.0, 1e-12);
  EXPECT_NEAR(m(b, 1, 0) / b00, 1.0, 1e-12);
  EXPECT_NEAR(m(b, 1, 1) / b00, 1.0, 1e-12);
  EXPECT_NEAR(m(b, 2, 2) / b00, 0.0, 1e-12);
  EXPECT_NEAR(m(b, 3, 3) / b00, 0.0, 1e-12);

  // 60 deg: Fresnel from Snell's law written out here.
  const double ci = 0.5, si = std::sqrt(0.75), ct = std::sqrt(1.0 - si * si / 2.25);
  const double rs = (ci - 1.5 * ct) / (ci + 1.5 * ct), rp = (1.5 * ci - ct) / (1.5 * ci + ct);
  const auto p = row_numbers(r.out, 2);
  const double p00 = m(p, 0, 0);
  EXPECT_DOUBLE_EQ(p00, p.at(5));  // m00 is brdf_per_sr
  EXPECT_NEAR(m(p, 0, 1) / p00, (rs * rs - rp * rp) / (rs * rs + rp * rp), 1e-12);
  EXPECT_NEAR(m(p, 2, 2) / p00, 2 * rs * rp / (rs * rs + rp * rp), 1e-12);
  EXPECT_NEAR(m(p, 3, 3) / p00, 2 * rs * rp / (rs * rs + rp * rp), 1e-12);
  for (const auto [i, j] :
       {std::pair{0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 0}, {2, 1}, {3, 0}, {3, 1}, {2, 3}, {3, 2}})
    EXPECT_EQ(m(p, i, j), 0.0) << i << j;

  const auto o = row_numbers(r.out, 3);
  const double o00 = m(o, 0, 0);
  EXPECT_NEAR(o00, o.at(5), 1e-15 * o.at(5));
  EXPECT_NE(m(o, 0, 2), 0.0);  // out of plane the s/p bases rotate: the matrix is full
  EXPECT_LE(std::hypot(m(o, 1, 0), m(o, 2, 0), m(o, 3, 0)), o00);
  EXPECT_LE(std::hypot(m(o, 0, 1), m(o, 0, 2), m(o, 0, 3)), o00);
}

TEST(CliDhr, LambertianIsRhoDAndThetaSColumnsAreOptional) {
  Scratch s("dhr_lambert");
  s.write("m.toml", "model = \"lambertian\"\nrho_d = 0.42\n");
  s.write("g.csv", "wavelength_um,theta_i_deg,phi_i_deg\n9,0,0\n9,60,0\n");
  const ToolResult r = s.run("dhr --model m.toml --geometry g.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto line = r.out.substr(r.out.find("9,60,0,") + 7);
  EXPECT_NEAR(std::stod(line), 0.42, 1e-14);
}

TEST(CliSunpos, SpaReferenceExampleAndBadTimeMessage) {
  Scratch s("sunpos");
  s.write("t.csv",
          "time_utc,lat_deg,lon_deg,elevation_m,delta_t_s\n"
          "2003-10-17T19:30:30Z,39.742476,-105.1786,1830.14,67\n");
  ToolResult r = s.run("sunpos --csv t.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  // Reda & Andreas (2004) example: azimuth 194.34024 deg (refraction does not change azimuth).
  const auto fields = r.out.substr(r.out.find("67,") + 3);
  const double zen = std::stod(fields);
  const double az = std::stod(fields.substr(fields.find(',') + 1));
  EXPECT_NEAR(az, 194.34024, 1e-4);
  // Unrefracted topocentric zenith: the paper's refracted 50.11162 deg at 820 hPa / 11 C plus
  // its refraction correction there (SPA eq 42: 0.01633 deg at e0 = 39.872 deg, 820 hPa, 11 C).
  EXPECT_NEAR(zen, 50.12795, 2e-4);
  s.write("bad.csv", "time_utc,lat_deg,lon_deg,elevation_m\nyesterday,0,0,0\n");
  r = s.run("sunpos --csv bad.csv");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("brdf sunpos: bad.csv:2: ", 0), 0u) << r.err;
}

}  // namespace
}  // namespace brdf::testing
