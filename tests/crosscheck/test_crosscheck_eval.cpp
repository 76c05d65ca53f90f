// Cross-check of the `brdf eval` and `brdf dhr` executables against the independent long-double
// reference of reference_models.h, on random geometries (fixed seed) and on the hard cases of
// DESIGN.md section 4: normal incidence, exact specular and backscatter, 1e-7 rad from them,
// theta = 89.9 and 89.999 deg, in-plane and out-of-plane, plus a scan across each lobe.
//
// Tolerance, per row: relative error <= 1e-9 + c_row wherever the reference value is >= 1e-300
// 1/sr (values below that floor, the far wings of narrow lobes, must be below it in the library
// too). c_row is the conditioning of f with respect to the interface angles. `brdf eval`
// converts each angle x (degrees, a double) to radians as fl(x fl(pi/180)), a relative
// perturbation of at most 2u (u = 2^-53) before any physics is done; no double-precision
// implementation can do better from these inputs. So
//   c_row = sum over x in (theta_i, phi_i, theta_s, phi_s) of max over +- of
//           |f(x (1 +- 2u)) - f(x)| / |f(x)|,
// evaluated with the long-double reference; to first order c_row = 2u sum_x kappa_x with
// kappa_x = |x d ln f / dx|, and it is also right where f is not differentiable (Phong's
// clamped base with k < 1). Measured, c_row exceeds 1e-9 only (a) 1e-7 rad out of plane
// from specular at theta = 89.999 deg for lobes narrower than ~0.01 rad (m = 0.001, k >= 1e5,
// c = 1000, s = 0.001, l_c = 1000 um): the deviation of phi_s from 180 deg (5.7e-6 deg)
// carries 2u of 180 deg, 4e-9 of itself, and the lobe exponent (tan theta_h / m)^2 ~ 8
// multiplies that by 16; and (b) at Phong's clamped base with k = 0.5 at 45 deg backscatter,
// where f is not differentiable. Each test prints the worst relative error, the worst among
// rows with c_row < 1e-10 (well conditioned) and the worst ratio to the allowed error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/crosscheck/reference_models.h"
#include "tests/tools/tool_runner.h"

namespace brdf::xcheck {
namespace {

using brdf::testing::Scratch;
using brdf::testing::ToolResult;

constexpr double kRelTol = 1e-9;
constexpr double kFloor = 1e-300;  // 1/sr; below it both must be below it
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
const std::string kNi = std::string(BRDF_DATA_DIR) + "/nk/Ni-Ordal.yml";

struct Row {
  double wl = 10, ti = 0, pi = 0, ts = 0, ps = 0;
};

struct Case {
  std::string label;
  RefSpec spec;
  double lobe_rad = 0.1;     // angular half-width of the specular lobe in the scattered direction
  int random_rows = 40;      // rows with all of lambda, theta_i, theta_s, phi_s random
  bool random_phi_i = true;  // half of the random rows also get a random phi_i
  int min_compared = 50;     // rows that must be above the floor (0: the model is identically 0)
  // MBK with K: K (eq 114) costs a series of quadratures per (lambda, theta_i); the random
  // rows then share 6 such pairs and randomize theta_s, phi_s, phi_i only.
  bool few_incidences = false;
};

RefSpec spec(const std::string& model, std::map<std::string, Real> num,
             std::map<std::string, std::string> opt = {}, std::map<std::string, bool> flag = {},
             std::string nk = "") {
  RefSpec s;
  s.model = model;
  s.num = std::move(num);
  s.opt = std::move(opt);
  s.flag = std::move(flag);
  s.nk_file = std::move(nk);
  return s;
}

std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string toml_of(const RefSpec& s) {
  std::ostringstream t;
  t << "model = \"" << s.model << "\"\n";
  for (const auto& [k, v] : s.num) t << k << " = " << fmt(static_cast<double>(v)) << "\n";
  for (const auto& [k, v] : s.opt) t << k << " = \"" << v << "\"\n";
  for (const auto& [k, v] : s.flag) t << k << " = " << (v ? "true" : "false") << "\n";
  if (!s.nk_file.empty()) t << "nk_file = \"" << s.nk_file << "\"\n";
  return t.str();
}

// Uniform in [0, 1) from the top 53 bits, so the sequence does not depend on the library's
// distribution implementation.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1p-53; }

bool uses_K(const RefSpec& s) {
  const auto it = s.flag.find("renormalize");
  return s.model.rfind("mbk", 0) == 0 && (it == s.flag.end() || it->second);
}

std::vector<Row> geometry_rows(const Case& c) {
  std::vector<Row> rows;
  // wavelengths alternate between 10 and 3.39 um over the hard rows
  int serial = 0;
  auto add = [&](double ti, double pi, double ts, double ps) {
    rows.push_back({serial++ % 2 ? 3.39 : 10.0, ti, pi, ts, ps});
  };
  const double d7 = 1e-7 * kRadToDeg;  // 1e-7 rad in degrees
  // normal incidence and normal viewing
  add(0, 0, 0, 0);
  for (double t : {1e-5, 30.0, 89.999})
    for (double ps : {0.0, 90.0, 180.0}) {
      add(0, 0, t, ps);
      add(t, 0, 0, ps);
    }
  for (double t : {0.0, 10.0, 45.0, 75.0, 89.9, 89.999}) {
    add(t, 0, t, 180);                              // exact specular
    add(t, 0, t, 0);                                // exact backscatter
    add(t, 0, t + d7 < 90 ? t + d7 : t - d7, 180);  // 1e-7 rad from specular, in plane
    if (t > d7) add(t, 0, t - d7, 180);
    add(t, 0, t + d7 < 90 ? t + d7 : t - d7, 0);  // 1e-7 rad from backscatter
    if (t > 0) {
      const double dphi = d7 / std::sin(t / kRadToDeg);  // 1e-7 rad out of plane
      add(t, 0, t, 180 + dphi);
      add(t, 0, t, 180 - dphi);
      add(t, 0, t, dphi);
    }
  }
  // grazing, in plane and out of plane, either direction
  for (double g : {89.9, 89.999})
    for (double other : {0.0, 60.0, 89.999})
      for (double ps : {0.0, 90.0, 180.0}) {
        add(other, 0, g, ps);
        add(g, 0, other, ps);
      }
  // phi_i != 0: exact specular and an out-of-plane pair
  add(40, 37, 40, 217);
  add(40, 37, 55, 300);
  // scan across the lobe: in plane either side, out of plane, and diagonal
  const double w = c.lobe_rad * kRadToDeg;
  for (double t : {0.0, 45.0, 85.0})
    for (double k : {0.3, 1.0, 3.0}) {
      const double off = k * w;
      if (t + off < 90) add(t, 0, t + off, 180);
      if (t - off >= 0) add(t, 0, t - off, 180);
      if (t > 0) {
        add(t, 0, t, 180 + std::min(170.0, off / std::sin(t / kRadToDeg)));
        const double o2 = off / std::sqrt(2.0);
        if (t + o2 < 90) add(t, 0, t + o2, 180 + std::min(170.0, o2 / std::sin(t / kRadToDeg)));
      } else {
        add(0, 0, off < 90 ? off : 89, 90);
      }
    }
  // random (fixed seed); with few_incidences, (lambda, theta_i) from a set of 6 pairs
  std::mt19937_64 rng(20240611);
  const double few_wl[] = {4.2, 8.7, 11.9}, few_ti[] = {17.3, 71.4};
  for (int k = 0; k < c.random_rows; ++k) {
    Row r;
    r.wl = 3 + 11 * uniform(rng);
    r.ti = 89.99 * uniform(rng);
    if (c.few_incidences || uses_K(c.spec)) {
      r.wl = few_wl[k % 3];
      r.ti = few_ti[(k / 3) % 2];
    }
    r.ts = 89.99 * uniform(rng);
    r.pi = (c.random_phi_i && k % 2) ? 360 * uniform(rng) : 0;
    r.ps = r.pi + 360 * uniform(rng);
    rows.push_back(r);
  }
  // at and beyond the horizon: empty output
  rows.push_back({10, 90, 0, 30, 180});
  rows.push_back({10, 30, 0, 90, 180});
  return rows;
}

std::string csv_of(const std::vector<Row>& rows, bool with_scatter = true) {
  std::ostringstream s;
  s << (with_scatter ? "wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg\n"
                     : "wavelength_um,theta_i_deg,phi_i_deg\n");
  for (const Row& r : rows) {
    s << fmt(r.wl) << ',' << fmt(r.ti) << ',' << fmt(r.pi);
    if (with_scatter) s << ',' << fmt(r.ts) << ',' << fmt(r.ps);
    s << '\n';
  }
  return s.str();
}

// Last column of each data line ("" when empty).
std::vector<std::string> last_column(const std::string& csv) {
  std::vector<std::string> out;
  std::istringstream in(csv);
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    out.push_back(line.substr(line.rfind(',') + 1));
  }
  return out;
}

std::string row_text(const Row& r) {
  return "lambda " + fmt(r.wl) + " um, theta_i " + fmt(r.ti) + ", phi_i " + fmt(r.pi) +
         ", theta_s " + fmt(r.ts) + ", phi_s " + fmt(r.ps) + " deg";
}

// One scratch folder per test (ctest runs the tests of this suite in parallel).
std::string scratch_name(const std::string& what) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  static int serial = 0;
  return what + "_" + (info ? std::string(info->name()) : std::string("none")) + "_" +
         std::to_string(++serial);
}

const std::string& eval_help() {
  static const std::string help = [] {
    Scratch s(scratch_name("xcheck_help"));
    return s.run("eval --help").out;
  }();
  return help;
}

bool in_catalogue(const std::string& model) {
  return eval_help().find("\n  " + model + "  ") != std::string::npos;
}

// c_row of the header: the reference's change when each interface angle is perturbed by 2u
// relative (either sign), summed over the angles, relative to f. K is held at the row's
// incidence (see RefModel::eval).
Real conditioning(const RefModel& model, const Row& r, Real f) {
  constexpr Real two_u = 0x1p-52L;
  const RefGeometry g0 = RefGeometry::from_degrees(r.ti, r.pi, r.ts, r.ps);
  Real sum = 0;
  for (int x = 0; x < 4; ++x) {
    Real worst = 0;
    for (Real sign : {-1.0L, 1.0L}) {
      Real a[4] = {r.ti, r.pi, r.ts, r.ps};
      a[x] *= 1 + sign * two_u;
      if (a[0] >= 90 || a[2] >= 90 ||
          a[x] == static_cast<Real>(x == 0   ? r.ti
                                    : x == 1 ? r.pi
                                    : x == 2 ? r.ts
                                             : r.ps))
        continue;
      const Real fp = model.eval(r.wl, RefGeometry::from_degrees(a[0], a[1], a[2], a[3]), g0);
      worst = std::max(worst, std::fabs(fp - f));
    }
    sum += worst;
  }
  return sum / std::fabs(f);
}

struct CaseResult {
  double worst = 0;        // worst relative error
  double worst_well = 0;   // worst among rows with c_row < 1e-10
  double worst_ratio = 0;  // worst relative error / (1e-9 + c_row)
  double worst_c = 0;      // largest c_row
};

// Runs `brdf eval` once for the case's whole geometry table and compares every row.
CaseResult check_case(const Case& c) {
  CaseResult res;
  if (!in_catalogue(c.spec.model)) {
    ADD_FAILURE() << c.label << ": model not in brdf eval --help";
    return res;
  }
  const std::vector<Row> rows = geometry_rows(c);
  Scratch s(scratch_name("xcheck_eval"));
  s.write("m.toml", toml_of(c.spec));
  s.write("g.csv", csv_of(rows));
  const ToolResult r = s.run("eval --model m.toml --geometry g.csv --out o.csv");
  EXPECT_EQ(r.status, 0) << c.label << ": " << r.err;
  if (r.status != 0) return res;
  const std::vector<std::string> got = last_column(s.read("o.csv"));
  EXPECT_EQ(got.size(), rows.size()) << c.label;
  if (got.size() != rows.size()) return res;
  const RefModel model(c.spec);
  int compared = 0, underflow = 0, horizon = 0;
  std::string worst_at, failures;
  int n_fail = 0;
  for (size_t k = 0; k < rows.size(); ++k) {
    const Row& g = rows[k];
    if (g.ti >= 90 || g.ts >= 90) {
      EXPECT_EQ(got[k], "") << c.label << ": " << row_text(g);
      ++horizon;
      continue;
    }
    EXPECT_FALSE(got[k].empty()) << c.label << ": " << row_text(g);
    if (got[k].empty()) continue;
    const double lib = std::strtod(got[k].c_str(), nullptr);  // std::stod throws on subnormals
    const Real ref = model.eval(g.wl, RefGeometry::from_degrees(g.ti, g.pi, g.ts, g.ps));
    EXPECT_TRUE(std::isfinite(lib)) << c.label << ": " << row_text(g);
    if (std::fabs(ref) < kFloor && std::fabs(lib) < kFloor) {
      ++underflow;
      continue;
    }
    ++compared;
    const double rel = static_cast<double>(std::fabs((static_cast<Real>(lib) - ref) / ref));
    const double cond = static_cast<double>(conditioning(model, g, ref));
    const double allowed = kRelTol + cond;
    res.worst_c = std::max(res.worst_c, cond);
    if (!(rel <= res.worst)) {
      res.worst = rel;
      worst_at = row_text(g);
    }
    if (cond < 1e-10) res.worst_well = std::max(res.worst_well, rel);
    if (!(rel / allowed <= res.worst_ratio)) res.worst_ratio = rel / allowed;
    if (!(rel <= allowed) && ++n_fail <= 8) {
      char b[240];
      std::snprintf(b, sizeof b, "\n  %s: brdf %.17g, reference %.19Lg, rel %.3g, allowed %.3g",
                    row_text(g).c_str(), lib, ref, rel, allowed);
      failures += b;
    }
  }
  std::printf(
      "[xcheck] %-58s %3d rows, %3d below 1e-300, worst rel %.2e (%s), well-conditioned "
      "%.2e, max c_row %.2e, worst rel/allowed %.3f\n",
      c.label.c_str(), compared, underflow, res.worst, worst_at.c_str(), res.worst_well,
      res.worst_c, res.worst_ratio);
  EXPECT_EQ(n_fail, 0) << c.label << ": " << n_fail << " row(s) above 1e-9 + c_row" << failures;
  EXPECT_GE(compared, c.min_compared) << c.label;
  EXPECT_EQ(horizon, 2);
  return res;
}

void check_all(const std::vector<Case>& cases) {
  CaseResult family;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.label);
    const CaseResult r = check_case(c);
    family.worst = std::max(family.worst, r.worst);
    family.worst_well = std::max(family.worst_well, r.worst_well);
    family.worst_ratio = std::max(family.worst_ratio, r.worst_ratio);
    family.worst_c = std::max(family.worst_c, r.worst_c);
  }
  std::printf(
      "[xcheck family] %-26s worst rel %.2e, well-conditioned rows %.2e, max c_row %.2e, "
      "worst rel/(1e-9 + c_row) %.3f\n",
      ::testing::UnitTest::GetInstance()->current_test_info()->name(), family.worst,
      family.worst_well, family.worst_c, family.worst_ratio);
}

// ---------------------------------------------------------------------------------------

TEST(CrossCheckEval, Lambertian) {
  check_all({{"lambertian rho_d=0.5", spec("lambertian", {{"rho_d", 0.5}})},
             {"lambertian rho_d=1", spec("lambertian", {{"rho_d", 1}})}});
}

TEST(CrossCheckEval, Phong) {
  check_all(
      {{"phong k=50 rho_d=0.1", spec("phong", {{"rho_s", 0.5}, {"k", 50}, {"rho_d", 0.1}}), 0.2},
       {"phong k=1e5", spec("phong", {{"rho_s", 0.9}, {"k", 1e5}, {"rho_d", 0}}), 0.005},
       {"phong k=0.5 (non-integer, clamped base)",
        spec("phong", {{"rho_s", 0.3}, {"k", 0.5}, {"rho_d", 0.2}}), 1.0}});
}

TEST(CrossCheckEval, BlinnPhong) {
  check_all(
      {{"blinn-phong k=50", spec("blinn-phong", {{"rho_s", 0.1}, {"k", 50}, {"rho_d", 0.3}}), 0.3},
       {"blinn-phong k=1e5", spec("blinn-phong", {{"rho_s", 0.2}, {"k", 1e5}, {"rho_d", 0}}), 0.01},
       {"blinn-phong k=1e8", spec("blinn-phong", {{"rho_s", 1}, {"k", 1e8}, {"rho_d", 0}}), 3e-4}});
}

TEST(CrossCheckEval, AshikhminShirley) {
  check_all(
      {{"ashikhmin-shirley k=100 n=1.5",
        spec("ashikhmin-shirley",
             {{"rho_s", 1}, {"k", 100}, {"rho_d", 0}, {"n", 1.5}, {"kappa", 0}}),
        0.2},
       {"ashikhmin-shirley k=1e5 n=4+10i rho_d=0.2",
        spec("ashikhmin-shirley",
             {{"rho_s", 0.8}, {"k", 1e5}, {"rho_d", 0.2}, {"n", 4}, {"kappa", 10}}),
        0.01},
       {"ashikhmin-shirley k=5 nk=Ni-Ordal",
        spec("ashikhmin-shirley", {{"rho_s", 0.6}, {"k", 5}, {"rho_d", 0.05}}, {}, {}, kNi), 1.0}});
}

TEST(CrossCheckEval, Priest) {
  check_all(
      {{"priest sigma_g=0.07 n=1.5",
        spec("priest", {{"rho_s", 1}, {"sigma_g", 0.07}, {"n", 1.5}, {"kappa", 0}}), 0.2},
       {"priest sigma_g=0.001 n=0.25+3i",
        spec("priest", {{"rho_s", 0.7}, {"sigma_g", 0.001}, {"n", 0.25}, {"kappa", 3}}), 0.003},
       {"priest sigma_g=0.7 nk=Ni-Ordal",
        spec("priest", {{"rho_s", 0.5}, {"sigma_g", 0.7}}, {}, {}, kNi), 1.0}});
}

TEST(CrossCheckEval, WardDuer) {
  check_all(
      {{"ward-duer m=0.1", spec("ward-duer", {{"rho_s", 1}, {"m", 0.1}, {"rho_d", 0.1}}), 0.2},
       {"ward-duer m=0.001", spec("ward-duer", {{"rho_s", 0.5}, {"m", 0.001}, {"rho_d", 0}}),
        0.002},
       {"ward-duer m=1", spec("ward-duer", {{"rho_s", 0.3}, {"m", 1}, {"rho_d", 0.2}}), 1.0}});
}

TEST(CrossCheckEval, TorranceSparrowAlternate) {
  const std::map<std::string, std::string> alt{{"form", "alternate"}};
  check_all(
      {{"torrance-sparrow alternate c=10 n=1.5",
        spec("torrance-sparrow",
             {{"rho_s", 1}, {"c", 10}, {"rho_d", 0.1}, {"n", 1.5}, {"kappa", 0}}, alt),
        0.2},
       {"torrance-sparrow alternate c=1000 n=4+10i",
        spec("torrance-sparrow",
             {{"rho_s", 0.8}, {"c", 1000}, {"rho_d", 0}, {"n", 4}, {"kappa", 10}}, alt),
        0.002},
       {"torrance-sparrow alternate c=1 nk=Ni-Ordal",
        spec("torrance-sparrow", {{"rho_s", 0.5}, {"c", 1}, {"rho_d", 0.05}}, alt, {}, kNi), 1.0}});
}

TEST(CrossCheckEval, TorranceSparrowOriginal) {
  const std::map<std::string, std::string> orig{{"form", "original"}};
  check_all({{"torrance-sparrow original c=10 B=2 n=1.5",
              spec("torrance-sparrow",
                   {{"rho_s", 1}, {"c", 10}, {"B", 2}, {"n", 1.5}, {"kappa", 0}}, orig),
              0.2},
             {"torrance-sparrow original c=100 B=50 n=0.25+3i",
              spec("torrance-sparrow",
                   {{"rho_s", 0.4}, {"c", 100}, {"B", 50}, {"n", 0.25}, {"kappa", 3}}, orig),
              0.02}});
}

TEST(CrossCheckEval, CookTorrance) {
  check_all(
      {{"cook-torrance m=0.1 n=1.5",
        spec("cook-torrance",
             {{"rho_s", 0.25}, {"m", 0.1}, {"rho_d", 0}, {"n", 1.5}, {"kappa", 0}}),
        0.2},
       {"cook-torrance m=0.001 n=4+10i",
        spec("cook-torrance",
             {{"rho_s", 0.25}, {"m", 0.001}, {"rho_d", 0}, {"n", 4}, {"kappa", 10}}),
        0.002},
       {"cook-torrance m=1 n=0.25+3i rho_d=0.3",
        spec("cook-torrance",
             {{"rho_s", 0.2}, {"m", 1}, {"rho_d", 0.3}, {"n", 0.25}, {"kappa", 3}}),
        1.0},
       {"cook-torrance m=0.01 n=1.4 (kappa=0)",
        spec("cook-torrance",
             {{"rho_s", 0.25}, {"m", 0.01}, {"rho_d", 0.01}, {"n", 1.4}, {"kappa", 0}}),
        0.02},
       {"cook-torrance m=0.3 nk=Ni-Ordal",
        spec("cook-torrance", {{"rho_s", 0.25}, {"m", 0.3}, {"rho_d", 0}}, {}, {}, kNi), 0.6}});
}

TEST(CrossCheckEval, CookTorranceHyperCauchy) {
  check_all(
      {{"cook-torrance-hyper-cauchy s=0.1 q=2 n=1.5",
        spec("cook-torrance-hyper-cauchy",
             {{"rho_s", 1}, {"s", 0.1}, {"q", 2}, {"rho_d", 0}, {"n", 1.5}, {"kappa", 0}}),
        0.3},
       {"cook-torrance-hyper-cauchy s=0.1 q=1.001 n=4+10i",
        spec("cook-torrance-hyper-cauchy",
             {{"rho_s", 1}, {"s", 0.1}, {"q", 1.001}, {"rho_d", 0.1}, {"n", 4}, {"kappa", 10}}),
        0.3},
       {"cook-torrance-hyper-cauchy s=0.001 q=3 n=0.25+3i",
        spec("cook-torrance-hyper-cauchy",
             {{"rho_s", 0.5}, {"s", 0.001}, {"q", 3}, {"rho_d", 0}, {"n", 0.25}, {"kappa", 3}}),
        0.003},
       {"cook-torrance-hyper-cauchy s=0.5 q=1.5 nk=Ni-Ordal",
        spec("cook-torrance-hyper-cauchy", {{"rho_s", 1}, {"s", 0.5}, {"q", 1.5}, {"rho_d", 0}}, {},
             {}, kNi),
        1.0}});
}

TEST(CrossCheckEval, Wellems) {
  check_all(
      {{"wellems s=0.1 q=2 n=1.5",
        spec("wellems",
             {{"rho_s", 1}, {"s", 0.1}, {"q", 2}, {"rho_d", 0.1}, {"n", 1.5}, {"kappa", 0}}),
        0.3},
       {"wellems s=0.02 q=1.0001 n=4+10i",
        spec("wellems",
             {{"rho_s", 1}, {"s", 0.02}, {"q", 1.0001}, {"rho_d", 0}, {"n", 4}, {"kappa", 10}}),
        0.05},
       {"wellems s=1 q=5 nk=Ni-Ordal",
        spec("wellems", {{"rho_s", 0.5}, {"s", 1}, {"q", 5}, {"rho_d", 0}}, {}, {}, kNi), 1.0}});
}

TEST(CrossCheckEval, BeardMaxwell) {
  check_all({{"beard-maxwell Table 3.2 B,s n=1.5",
              spec("beard-maxwell", {{"rho_s", 1},
                                     {"B", 0.1141},
                                     {"s", 0.2051},
                                     {"omega", 0.5},
                                     {"tau", 0.5},
                                     {"rho_v", 0},
                                     {"rho_d", 0},
                                     {"n", 1.5},
                                     {"kappa", 0}}),
              0.4},
             {"beard-maxwell rho_v=0.3 rho_d=0.1 Omega=0.1 tau=2 n=0.25+3i",
              spec("beard-maxwell", {{"rho_s", 0.8},
                                     {"B", 3},
                                     {"s", 0.01},
                                     {"omega", 0.1},
                                     {"tau", 2},
                                     {"rho_v", 0.3},
                                     {"rho_d", 0.1},
                                     {"n", 0.25},
                                     {"kappa", 3}}),
              0.02},
             {"beard-maxwell s=1 nk=Ni-Ordal",
              spec("beard-maxwell",
                   {{"rho_s", 1},
                    {"B", 0.5},
                    {"s", 1},
                    {"omega", 2},
                    {"tau", 0.1},
                    {"rho_v", 0.05},
                    {"rho_d", 0.01}},
                   {}, {}, kNi),
              1.0}});
}

TEST(CrossCheckEval, SandfordRobertson) {
  const std::map<std::string, std::string> ec{{"normalization", "energy-conserving"}};
  const std::map<std::string, std::string> ap{{"normalization", "as-printed"}};
  check_all(
      {{"sandford-robertson energy-conserving defaults",
        spec("sandford-robertson", {{"rho_v", 0.1}, {"epsilon0", 0.5}, {"b", 0.5}, {"c", 0.2}}, ec),
        0.4},
       {"sandford-robertson as-printed defaults",
        spec("sandford-robertson", {{"rho_v", 0.1}, {"epsilon0", 0.5}, {"b", 0.5}, {"c", 0.2}}, ap),
        0.4},
       {"sandford-robertson energy-conserving c=0.01 b=0.9",
        spec("sandford-robertson", {{"rho_v", 0.1}, {"epsilon0", 0.4}, {"b", 0.9}, {"c", 0.01}},
             ec),
        0.02},
       {"sandford-robertson as-printed c=0.999 b=0",
        spec("sandford-robertson", {{"rho_v", 0.3}, {"epsilon0", 0.2}, {"b", 0}, {"c", 0.999}}, ap),
        1.0},
       {"sandford-robertson energy-conserving c=1e-3 b=0.2",
        spec("sandford-robertson", {{"rho_v", 0}, {"epsilon0", 0.6}, {"b", 0.2}, {"c", 1e-3}}, ec),
        0.002}});
}

TEST(CrossCheckEval, CookTorranceVolumetric) {
  check_all(
      {{"cook-torrance-volumetric m=0.1 rho_v=0.2 rho_d=0.1 n=1.5",
        spec("cook-torrance-volumetric",
             {{"rho_s", 1}, {"m", 0.1}, {"rho_v", 0.2}, {"rho_d", 0.1}, {"n", 1.5}, {"kappa", 0}}),
        0.2},
       {"cook-torrance-volumetric m=0.001 n=4+10i",
        spec("cook-torrance-volumetric",
             {{"rho_s", 1}, {"m", 0.001}, {"rho_v", 0.05}, {"rho_d", 0}, {"n", 4}, {"kappa", 10}}),
        0.002}});
}

TEST(CrossCheckEval, MicrofacetCompositions) {
  const std::map<std::string, Real> all{
      {"rho_s", 0.7}, {"rho_v", 0.1}, {"rho_d", 0.05}, {"m", 0.05},  {"sigma_g", 0.03},
      {"k", 1e4},     {"s", 0.08},    {"q", 1.3},      {"c", 0.05},  {"B", 0.2},
      {"m_x", 0.05},  {"m_y", 0.3},   {"k_x", 10},     {"k_y", 1e4}, {"omega", 0.3},
      {"tau", 0.7},   {"R0", 0.04},   {"b", 0.4},      {"n", 4},     {"kappa", 10}};
  auto comp = [&](std::string d, std::string f, std::string g, std::string v, std::string p,
                  std::string s) {
    return spec("microfacet", all,
                {{"distribution", d},
                 {"fresnel", f},
                 {"geometry", g},
                 {"volumetric", v},
                 {"prefactor", p},
                 {"sigma", s}});
  };
  check_all(
      {{"microfacet eq 75 defaults (beckmann exact cook-torrance bm)",
        comp("beckmann", "exact", "cook-torrance", "beard-maxwell", "1", "cross-section"), 0.1},
       {"microfacet gaussian schlick torrance-sparrow sr-V ward-duer",
        comp("gaussian", "schlick", "torrance-sparrow", "sandford-robertson", "ward-duer",
             "cross-section"),
        0.05},
       {"microfacet cosine-lobe sr-F beard-maxwell-G ashikhmin-shirley",
        comp("cosine-lobe", "sandford-robertson", "beard-maxwell", "none", "ashikhmin-shirley",
             "none"),
        0.02},
       {"microfacet hyper-cauchy none none P=4 no sigma",
        comp("hyper-cauchy", "none", "none", "none", "4", "none"), 0.15},
       {"microfacet trowbridge-reitz exact cook-torrance",
        comp("trowbridge-reitz", "exact", "cook-torrance", "none", "1", "cross-section"), 0.1},
       {"microfacet modified-cauchy exact beard-maxwell bm-V",
        comp("modified-cauchy", "exact", "beard-maxwell", "beard-maxwell", "1", "cross-section"),
        0.15},
       {"microfacet beckmann-anisotropic exact cook-torrance",
        comp("beckmann-anisotropic", "exact", "cook-torrance", "none", "1", "cross-section"), 0.1},
       {"microfacet cosine-lobe-anisotropic schlick none",
        comp("cosine-lobe-anisotropic", "schlick", "none", "none", "1", "cross-section"), 0.02}});
}

TEST(CrossCheckEval, CookTorranceQ) {
  check_all(
      {{"cook-torrance-q m=0.3 n=4.0605+12.497i",
        spec("cook-torrance-q", {{"rho_s", 1}, {"m", 0.3}, {"n", 4.0605}, {"kappa", 12.497}}), 0.6},
       {"cook-torrance-q m=0.001 n=0.25+3i",
        spec("cook-torrance-q", {{"rho_s", 2}, {"m", 0.001}, {"n", 0.25}, {"kappa", 3}}), 0.002},
       {"cook-torrance-q m=1 n=1.4 (kappa=0)",
        spec("cook-torrance-q", {{"rho_s", 1}, {"m", 1}, {"n", 1.4}, {"kappa", 0}}), 1.0},
       {"cook-torrance-q m=0.05 nk=Ni-Ordal",
        spec("cook-torrance-q", {{"rho_s", 1}, {"m", 0.05}}, {}, {}, kNi), 0.1}});
}

TEST(CrossCheckEval, Mbk) {
  const std::map<std::string, bool> on{{"renormalize", true}}, off{{"renormalize", false}};
  check_all(
      {{"mbk sigma_s=1 lc=20 n=4.0605+12.497i K",
        spec("mbk", {{"sigma_s_um", 1}, {"lc_um", 20}, {"n", 4.0605}, {"kappa", 12.497}}, {}, on),
        0.2},
       {"mbk sigma_s=1 lc=20 n=4.0605+12.497i K=1",
        spec("mbk", {{"sigma_s_um", 1}, {"lc_um", 20}, {"n", 4.0605}, {"kappa", 12.497}}, {}, off),
        0.2},
       {"mbk g~1e-4 sigma_s=0.008 lc=10 n=1.4 K",
        spec("mbk", {{"sigma_s_um", 0.008}, {"lc_um", 10}, {"n", 1.4}, {"kappa", 0}}, {}, on), 0.3},
       {"mbk g~2000 sigma_s=11 lc=100 n=4+10i K",
        spec("mbk", {{"sigma_s_um", 11}, {"lc_um", 100}, {"n", 4}, {"kappa", 10}}, {}, on), 0.2},
       {"mbk sigma_s=0.3 lc=300 n=0.25+3i K=1",
        spec("mbk", {{"sigma_s_um", 0.3}, {"lc_um", 300}, {"n", 0.25}, {"kappa", 3}}, {}, off),
        0.01},
       {"mbk sigma_s=2 lc=40 nk=Ni-Ordal K",
        spec("mbk", {{"sigma_s_um", 2}, {"lc_um", 40}}, {}, on, kNi), 0.1},
       {"mbk sigma_s=0 (f = 0)",
        spec("mbk", {{"sigma_s_um", 0}, {"lc_um", 20}, {"n", 4}, {"kappa", 10}}, {}, on), 0.1, 10,
        true, 0}});
}

TEST(CrossCheckEval, MbkPolished) {
  const std::map<std::string, bool> on{{"renormalize", true}}, off{{"renormalize", false}};
  check_all(
      {{"mbk-polished sigma_s=0.071 lc=10 n=4.0605+12.497i K",
        spec("mbk-polished",
             {{"sigma_s_um", 0.071}, {"lc_um", 10}, {"n", 4.0605}, {"kappa", 12.497}}, {}, on),
        0.3},
       {"mbk-polished sigma_s=0.071 lc=10 K=1",
        spec("mbk-polished",
             {{"sigma_s_um", 0.071}, {"lc_um", 10}, {"n", 4.0605}, {"kappa", 12.497}}, {}, off),
        0.3},
       {"mbk-polished lc=1000 n=0.25+3i K (narrow)",
        spec("mbk-polished", {{"sigma_s_um", 0.01}, {"lc_um", 1000}, {"n", 0.25}, {"kappa", 3}}, {},
             on),
        0.003},
       {"mbk-polished lc=2 n=1.4 K (wide)",
        spec("mbk-polished", {{"sigma_s_um", 0.05}, {"lc_um", 2}, {"n", 1.4}, {"kappa", 0}}, {},
             on),
        1.0},
       {"mbk-polished nk=Ni-Ordal K",
        spec("mbk-polished", {{"sigma_s_um", 0.02}, {"lc_um", 30}}, {}, on, kNi), 0.1}});
}

TEST(CrossCheckEval, MbkRough) {
  const std::map<std::string, bool> on{{"renormalize", true}}, off{{"renormalize", false}};
  check_all(
      {{"mbk-rough sigma_s=25 lc=250 n=4.0605+12.497i K",
        spec("mbk-rough", {{"sigma_s_um", 25}, {"lc_um", 250}, {"n", 4.0605}, {"kappa", 12.497}},
             {}, on),
        0.3},
       {"mbk-rough sigma_s=25 lc=250 K=1",
        spec("mbk-rough", {{"sigma_s_um", 25}, {"lc_um", 250}, {"n", 4.0605}, {"kappa", 12.497}},
             {}, off),
        0.3},
       {"mbk-rough sigma_s=1 lc=1000 n=4+10i K (narrow)",
        spec("mbk-rough", {{"sigma_s_um", 1}, {"lc_um", 1000}, {"n", 4}, {"kappa", 10}}, {}, on),
        0.003},
       {"mbk-rough sigma_s=20 lc=10 n=1.4 K (wide)",
        spec("mbk-rough", {{"sigma_s_um", 20}, {"lc_um", 10}, {"n", 1.4}, {"kappa", 0}}, {}, on),
        1.0}});
}

// ---------------------------------------------------------------------------------------
// brdf dhr against the reference's own quadrature of eq 28
// ---------------------------------------------------------------------------------------

void check_dhr(const std::string& label, const RefSpec& sp, double lobe_rad,
               std::vector<double> theta_i, double wavelength_um, double tol,
               double closed_form_tol = 0) {
  if (!in_catalogue(sp.model)) {
    ADD_FAILURE() << label << ": model not in brdf eval --help";
    return;
  }
  std::vector<Row> rows;
  for (double t : theta_i) rows.push_back({wavelength_um, t, 0, 0, 0});
  Scratch s(scratch_name("xcheck_dhr"));
  s.write("m.toml", toml_of(sp));
  s.write("g.csv", csv_of(rows, false));
  const ToolResult r = s.run("dhr --model m.toml --geometry g.csv --out o.csv");
  ASSERT_EQ(r.status, 0) << label << ": " << r.err;
  EXPECT_TRUE(r.err.empty()) << label << ": " << r.err;
  const std::vector<std::string> got = last_column(s.read("o.csv"));
  ASSERT_EQ(got.size(), rows.size());
  const RefModel model(sp);
  double worst = 0;
  for (size_t k = 0; k < rows.size(); ++k) {
    ASSERT_FALSE(got[k].empty());
    const double lib = std::strtod(got[k].c_str(), nullptr);  // std::stod throws on subnormals
    const Real ref = reference_dhr(model, wavelength_um, rows[k].ti, lobe_rad, 1e-10L);
    const double rel = static_cast<double>(std::fabs((static_cast<Real>(lib) - ref) / ref));
    worst = std::max(worst, rel);
    EXPECT_LE(rel, tol) << label << ": theta_i " << rows[k].ti << " deg: brdf dhr " << fmt(lib)
                        << ", reference " << fmt(static_cast<double>(ref));
    if (closed_form_tol > 0 && sp.model == "sandford-robertson") {
      // documented: DHR = 1 - epsilon0 F_s(theta_i) with the energy-conserving normalization
      const Real b = sp.num.at("b"), ci = cos_deg(rows[k].ti), si = sin_deg(rows[k].ti);
      const Real Fs = ci * ci / (ci * ci + b * b * si * si) * sandford_robertson_inv_Gs(b, true);
      const Real expect = 1 - sp.num.at("epsilon0") * Fs;
      EXPECT_NEAR(static_cast<double>(ref), static_cast<double>(expect),
                  closed_form_tol * static_cast<double>(expect))
          << label << " theta_i " << rows[k].ti;
    }
  }
  std::printf("[xcheck] dhr %-54s %zu rows, worst rel %.2e\n", label.c_str(), rows.size(), worst);
}

constexpr double kDhrTol = 1e-8;

TEST(CrossCheckDhr, CookTorrance) {
  check_dhr(
      "cook-torrance m=0.1 n=1.5",
      spec("cook-torrance", {{"rho_s", 0.25}, {"m", 0.1}, {"rho_d", 0}, {"n", 1.5}, {"kappa", 0}}),
      0.1, {0, 60, 80}, 10, kDhrTol);
  check_dhr("cook-torrance m=0.005 n=4+10i (peak ~1e5 1/sr)",
            spec("cook-torrance",
                 {{"rho_s", 0.25}, {"m", 0.005}, {"rho_d", 0.1}, {"n", 4}, {"kappa", 10}}),
            0.005, {0, 85}, 10, kDhrTol);
}

TEST(CrossCheckDhr, SandfordRobertsonAndBeardMaxwell) {
  check_dhr("sandford-robertson energy-conserving c=0.05",
            spec("sandford-robertson", {{"rho_v", 0.1}, {"epsilon0", 0.5}, {"b", 0.5}, {"c", 0.05}},
                 {{"normalization", "energy-conserving"}}),
            0.05, {0, 80}, 10, kDhrTol, 1e-9);
  check_dhr("beard-maxwell rho_v=0.2 rho_d=0.05 n=0.25+3i",
            spec("beard-maxwell", {{"rho_s", 1},
                                   {"B", 0.1141},
                                   {"s", 0.2051},
                                   {"omega", 0.5},
                                   {"tau", 0.5},
                                   {"rho_v", 0.2},
                                   {"rho_d", 0.05},
                                   {"n", 0.25},
                                   {"kappa", 3}}),
            0.2, {0, 75}, 10, kDhrTol);
}

TEST(CrossCheckDhr, WaveOptics) {
  check_dhr("mbk sigma_s=1 lc=20 n=4.0605+12.497i K",
            spec("mbk", {{"sigma_s_um", 1}, {"lc_um", 20}, {"n", 4.0605}, {"kappa", 12.497}}, {},
                 {{"renormalize", true}}),
            0.2, {0, 60}, 10, kDhrTol);
  check_dhr("cook-torrance-q m=0.3 n=4+10i",
            spec("cook-torrance-q", {{"rho_s", 1}, {"m", 0.3}, {"n", 4}, {"kappa", 10}}), 0.3,
            {0, 50}, 8, kDhrTol);
}

}  // namespace
}  // namespace brdf::xcheck
