// Cross-check of the `brdf eval` and `brdf dhr` executables against the independent long-double
// reference of reference_models.h, on random geometries (fixed seed) and on the hard cases of
// DESIGN.md section 4: normal incidence, exact specular and backscatter, 1e-7 rad from them,
// theta = 89.9 and 89.999 deg, in-plane and out-of-plane, plus a scan across each lobe.
//
// Tolerance: relative error <= 1e-9 wherever the reference value is >= 1e-300 1/sr. Values
// below that floor (the far wings of narrow lobes, which underflow in double) must be below
// it in the library too. Each test prints the worst relative error per parameter set.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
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
const std::string kNi = std::string(BRDF_SHARED_DIR) + "/data/nk/Ni-Ordal.yml";

struct Row {
  double wl = 10, ti = 0, pi = 0, ts = 0, ps = 0;
};

struct Case {
  std::string label;
  RefSpec spec;
  double lobe_rad = 0.1;   // angular half-width of the specular lobe in the scattered direction
  int random_rows = 120;   // rows with all of lambda, theta_i, theta_s, phi_s random
  bool random_phi_i = true;  // half of the random rows also get a random phi_i
  int min_compared = 50;     // rows that must be above the floor (0: the model is identically 0)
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

std::vector<Row> geometry_rows(const Case& c) {
  std::vector<Row> rows;
  const double d7 = 1e-7 * kRadToDeg;  // 1e-7 rad in degrees
  const std::vector<double> hard_theta{0, 10, 30, 45, 60, 75, 85, 89.9, 89.999};
  for (double wl : {10.0, 3.39}) {
    // normal incidence and normal viewing
    rows.push_back({wl, 0, 0, 0, 0});
    for (double t : {1e-5, 5.0, 30.0, 60.0, 89.9, 89.999})
      for (double ps : {0.0, 90.0, 180.0}) {
        rows.push_back({wl, 0, 0, t, ps});
        rows.push_back({wl, t, 0, 0, ps});
      }
    for (double t : hard_theta) {
      rows.push_back({wl, t, 0, t, 180});  // exact specular
      rows.push_back({wl, t, 0, t, 0});    // exact backscatter
      rows.push_back({wl, t, 0, t + d7 < 90 ? t + d7 : t - d7, 180});  // 1e-7 rad, in plane
      if (t > d7) rows.push_back({wl, t, 0, t - d7, 180});
      rows.push_back({wl, t, 0, t + d7 < 90 ? t + d7 : t - d7, 0});  // near backscatter
      if (t > 0) {
        const double dphi = d7 / std::sin(t / kRadToDeg);  // 1e-7 rad out of plane
        rows.push_back({wl, t, 0, t, 180 + dphi});
        rows.push_back({wl, t, 0, t, 180 - dphi});
        rows.push_back({wl, t, 0, t, dphi});
      }
    }
    // grazing, in plane and out of plane, either direction
    for (double g : {89.9, 89.999})
      for (double other : {0.0, 30.0, 60.0, 89.9, 89.999})
        for (double ps : {0.0, 90.0, 135.0, 180.0}) {
          rows.push_back({wl, other, 0, g, ps});
          rows.push_back({wl, g, 0, other, ps});
        }
    // phi_i != 0: exact specular and an out-of-plane pair
    rows.push_back({wl, 40, 37, 40, 217});
    rows.push_back({wl, 40, 37, 55, 300});
  }
  // scan across the lobe
  const double w = c.lobe_rad * kRadToDeg;
  for (double wl : {10.6, 3.39})
    for (double t : {0.0, 20.0, 45.0, 70.0, 85.0})
      for (double k : {0.3, 1.0, 2.0, 3.0, 5.0}) {
        const double off = k * w;
        if (t + off < 90) rows.push_back({wl, t, 0, t + off, 180});
        if (t - off >= 0) rows.push_back({wl, t, 0, t - off, 180});
        if (t > 0) {
          rows.push_back({wl, t, 0, t, 180 + std::min(170.0, off / std::sin(t / kRadToDeg))});
          const double o2 = off / std::sqrt(2.0);
          if (t + o2 < 90)
            rows.push_back({wl, t, 0, t + o2, 180 + std::min(170.0, o2 / std::sin(t / kRadToDeg))});
        } else {
          rows.push_back({wl, 0, 0, off < 90 ? off : 89, 90});
        }
      }
  // random (fixed seed)
  std::mt19937_64 rng(20240611);
  for (int k = 0; k < c.random_rows; ++k) {
    Row r;
    r.wl = 3 + 11 * uniform(rng);
    r.ti = 89.99 * uniform(rng);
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

const std::string& eval_help() {
  static const std::string help = [] {
    Scratch s("xcheck_help");
    return s.run("eval --help").out;
  }();
  return help;
}

bool in_catalogue(const std::string& model) {
  return eval_help().find("\n  " + model + "  ") != std::string::npos;
}

// Runs `brdf eval` once for the case's whole geometry table and compares every row.
void check_case(const Case& c) {
  if (!in_catalogue(c.spec.model)) {
    std::printf("[xcheck] %-58s skipped: model not in brdf eval --help\n", c.label.c_str());
    return;
  }
  const std::vector<Row> rows = geometry_rows(c);
  Scratch s("xcheck_eval");
  s.write("m.toml", toml_of(c.spec));
  s.write("g.csv", csv_of(rows));
  const ToolResult r = s.run("eval --model m.toml --geometry g.csv --out o.csv");
  ASSERT_EQ(r.status, 0) << c.label << ": " << r.err;
  const std::vector<std::string> got = last_column(s.read("o.csv"));
  ASSERT_EQ(got.size(), rows.size()) << c.label;
  const RefModel model(c.spec);
  double worst = 0;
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
    ASSERT_FALSE(got[k].empty()) << c.label << ": " << row_text(g);
    const double lib = std::stod(got[k]);
    const Real ref = model.eval(g.wl, RefGeometry::from_degrees(g.ti, g.pi, g.ts, g.ps));
    ASSERT_TRUE(std::isfinite(lib)) << c.label << ": " << row_text(g);
    if (std::fabs(ref) < kFloor && std::fabs(lib) < kFloor) {
      ++underflow;
      continue;
    }
    ++compared;
    const double rel = static_cast<double>(std::fabs((static_cast<Real>(lib) - ref) / ref));
    if (!(rel <= worst)) {
      worst = rel;
      worst_at = row_text(g);
    }
    if (!(rel <= kRelTol) && ++n_fail <= 8) {
      char b[200];
      std::snprintf(b, sizeof b, "\n  %s: brdf %.17g, reference %.19Lg, rel %.3g", row_text(g).c_str(),
                    lib, ref, rel);
      failures += b;
    }
  }
  std::printf("[xcheck] %-58s %3d rows, %3d below 1e-300, worst rel %.2e (%s)\n", c.label.c_str(),
              compared, underflow, worst, worst_at.c_str());
  EXPECT_EQ(n_fail, 0) << c.label << ": " << n_fail << " row(s) above " << kRelTol << failures;
  EXPECT_GE(compared, c.min_compared) << c.label;
  EXPECT_EQ(horizon, 2);
}

void check_all(const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    SCOPED_TRACE(c.label);
    check_case(c);
  }
}

// ---------------------------------------------------------------------------------------

TEST(CrossCheckEval, Lambertian) {
  check_all({{"lambertian rho_d=0.5", spec("lambertian", {{"rho_d", 0.5}})},
             {"lambertian rho_d=1", spec("lambertian", {{"rho_d", 1}})}});
}

TEST(CrossCheckEval, Phong) {
  check_all({{"phong k=50 rho_d=0.1", spec("phong", {{"rho_s", 0.5}, {"k", 50}, {"rho_d", 0.1}}), 0.2},
             {"phong k=1e5", spec("phong", {{"rho_s", 0.9}, {"k", 1e5}, {"rho_d", 0}}), 0.005},
             {"phong k=0.5 (non-integer, clamped base)",
              spec("phong", {{"rho_s", 0.3}, {"k", 0.5}, {"rho_d", 0.2}}), 1.0}});
}

TEST(CrossCheckEval, BlinnPhong) {
  check_all({{"blinn-phong k=50", spec("blinn-phong", {{"rho_s", 0.1}, {"k", 50}, {"rho_d", 0.3}}), 0.3},
             {"blinn-phong k=1e5", spec("blinn-phong", {{"rho_s", 0.2}, {"k", 1e5}, {"rho_d", 0}}), 0.01},
             {"blinn-phong k=1e8", spec("blinn-phong", {{"rho_s", 1}, {"k", 1e8}, {"rho_d", 0}}), 3e-4}});
}

TEST(CrossCheckEval, AshikhminShirley) {
  check_all({{"ashikhmin-shirley k=100 n=1.5",
              spec("ashikhmin-shirley", {{"rho_s", 1}, {"k", 100}, {"rho_d", 0}, {"n", 1.5}, {"kappa", 0}}), 0.2},
             {"ashikhmin-shirley k=1e5 n=4+10i rho_d=0.2",
              spec("ashikhmin-shirley", {{"rho_s", 0.8}, {"k", 1e5}, {"rho_d", 0.2}, {"n", 4}, {"kappa", 10}}), 0.01},
             {"ashikhmin-shirley k=5 nk=Ni-Ordal",
              spec("ashikhmin-shirley", {{"rho_s", 0.6}, {"k", 5}, {"rho_d", 0.05}}, {}, {}, kNi), 1.0}});
}

TEST(CrossCheckEval, Priest) {
  check_all({{"priest sigma_g=0.07 n=1.5", spec("priest", {{"rho_s", 1}, {"sigma_g", 0.07}, {"n", 1.5}, {"kappa", 0}}), 0.2},
             {"priest sigma_g=0.001 n=0.25+3i",
              spec("priest", {{"rho_s", 0.7}, {"sigma_g", 0.001}, {"n", 0.25}, {"kappa", 3}}), 0.003},
             {"priest sigma_g=0.7 nk=Ni-Ordal", spec("priest", {{"rho_s", 0.5}, {"sigma_g", 0.7}}, {}, {}, kNi), 1.0}});
}

TEST(CrossCheckEval, WardDuer) {
  check_all({{"ward-duer m=0.1", spec("ward-duer", {{"rho_s", 1}, {"m", 0.1}, {"rho_d", 0.1}}), 0.2},
             {"ward-duer m=0.001", spec("ward-duer", {{"rho_s", 0.5}, {"m", 0.001}, {"rho_d", 0}}), 0.002},
             {"ward-duer m=1", spec("ward-duer", {{"rho_s", 0.3}, {"m", 1}, {"rho_d", 0.2}}), 1.0}});
}

TEST(CrossCheckEval, TorranceSparrowAlternate) {
  const std::map<std::string, std::string> alt{{"form", "alternate"}};
  check_all({{"torrance-sparrow alternate c=10 n=1.5",
              spec("torrance-sparrow", {{"rho_s", 1}, {"c", 10}, {"rho_d", 0.1}, {"n", 1.5}, {"kappa", 0}}, alt), 0.2},
             {"torrance-sparrow alternate c=1000 n=4+10i",
              spec("torrance-sparrow", {{"rho_s", 0.8}, {"c", 1000}, {"rho_d", 0}, {"n", 4}, {"kappa", 10}}, alt), 0.002},
             {"torrance-sparrow alternate c=1 nk=Ni-Ordal",
              spec("torrance-sparrow", {{"rho_s", 0.5}, {"c", 1}, {"rho_d", 0.05}}, alt, {}, kNi), 1.0}});
}

TEST(CrossCheckEval, TorranceSparrowOriginal) {
  const std::map<std::string, std::string> orig{{"form", "original"}};
  check_all({{"torrance-sparrow original c=10 B=2 n=1.5",
              spec("torrance-sparrow", {{"rho_s", 1}, {"c", 10}, {"B", 2}, {"n", 1.5}, {"kappa", 0}}, orig), 0.2},
             {"torrance-sparrow original c=100 B=50 n=0.25+3i",
              spec("torrance-sparrow", {{"rho_s", 0.4}, {"c", 100}, {"B", 50}, {"n", 0.25}, {"kappa", 3}}, orig), 0.02}});
}

TEST(CrossCheckEval, CookTorrance) {
  check_all({{"cook-torrance m=0.1 n=1.5", spec("cook-torrance", {{"rho_s", 0.25}, {"m", 0.1}, {"rho_d", 0}, {"n", 1.5}, {"kappa", 0}}), 0.2},
             {"cook-torrance m=0.001 n=4+10i",
              spec("cook-torrance", {{"rho_s", 0.25}, {"m", 0.001}, {"rho_d", 0}, {"n", 4}, {"kappa", 10}}), 0.002},
             {"cook-torrance m=1 n=0.25+3i rho_d=0.3",
              spec("cook-torrance", {{"rho_s", 0.2}, {"m", 1}, {"rho_d", 0.3}, {"n", 0.25}, {"kappa", 3}}), 1.0},
             {"cook-torrance m=0.01 n=1.4 (kappa=0)",
              spec("cook-torrance", {{"rho_s", 0.25}, {"m", 0.01}, {"rho_d", 0.01}, {"n", 1.4}, {"kappa", 0}}), 0.02},
             {"cook-torrance m=0.3 nk=Ni-Ordal", spec("cook-torrance", {{"rho_s", 0.25}, {"m", 0.3}, {"rho_d", 0}}, {}, {}, kNi), 0.6}});
}

TEST(CrossCheckEval, CookTorranceHyperCauchy) {
  check_all({{"cook-torrance-hyper-cauchy s=0.1 q=2 n=1.5",
              spec("cook-torrance-hyper-cauchy", {{"rho_s", 1}, {"s", 0.1}, {"q", 2}, {"rho_d", 0}, {"n", 1.5}, {"kappa", 0}}), 0.3},
             {"cook-torrance-hyper-cauchy s=0.1 q=1.001 n=4+10i",
              spec("cook-torrance-hyper-cauchy", {{"rho_s", 1}, {"s", 0.1}, {"q", 1.001}, {"rho_d", 0.1}, {"n", 4}, {"kappa", 10}}), 0.3},
             {"cook-torrance-hyper-cauchy s=0.001 q=3 n=0.25+3i",
              spec("cook-torrance-hyper-cauchy", {{"rho_s", 0.5}, {"s", 0.001}, {"q", 3}, {"rho_d", 0}, {"n", 0.25}, {"kappa", 3}}), 0.003},
             {"cook-torrance-hyper-cauchy s=0.5 q=1.5 nk=Ni-Ordal",
              spec("cook-torrance-hyper-cauchy", {{"rho_s", 1}, {"s", 0.5}, {"q", 1.5}, {"rho_d", 0}}, {}, {}, kNi), 1.0}});
}

TEST(CrossCheckEval, Wellems) {
  check_all({{"wellems s=0.1 q=2 n=1.5",
              spec("wellems", {{"rho_s", 1}, {"s", 0.1}, {"q", 2}, {"rho_d", 0.1}, {"n", 1.5}, {"kappa", 0}}), 0.3},
             {"wellems s=0.02 q=1.0001 n=4+10i",
              spec("wellems", {{"rho_s", 1}, {"s", 0.02}, {"q", 1.0001}, {"rho_d", 0}, {"n", 4}, {"kappa", 10}}), 0.05},
             {"wellems s=1 q=5 nk=Ni-Ordal", spec("wellems", {{"rho_s", 0.5}, {"s", 1}, {"q", 5}, {"rho_d", 0}}, {}, {}, kNi), 1.0}});
}

TEST(CrossCheckEval, BeardMaxwell) {
  check_all({{"beard-maxwell Table 3.2 B,s n=1.5",
              spec("beard-maxwell", {{"rho_s", 1}, {"B", 0.1141}, {"s", 0.2051}, {"omega", 0.5}, {"tau", 0.5},
                                     {"rho_v", 0}, {"rho_d", 0}, {"n", 1.5}, {"kappa", 0}}), 0.4},
             {"beard-maxwell rho_v=0.3 rho_d=0.1 Omega=0.1 tau=2 n=0.25+3i",
              spec("beard-maxwell", {{"rho_s", 0.8}, {"B", 3}, {"s", 0.01}, {"omega", 0.1}, {"tau", 2},
                                     {"rho_v", 0.3}, {"rho_d", 0.1}, {"n", 0.25}, {"kappa", 3}}), 0.02},
             {"beard-maxwell s=1 nk=Ni-Ordal",
              spec("beard-maxwell", {{"rho_s", 1}, {"B", 0.5}, {"s", 1}, {"omega", 2}, {"tau", 0.1},
                                     {"rho_v", 0.05}, {"rho_d", 0.01}}, {}, {}, kNi), 1.0}});
}

TEST(CrossCheckEval, SandfordRobertson) {
  const std::map<std::string, std::string> ec{{"normalization", "energy-conserving"}};
  const std::map<std::string, std::string> ap{{"normalization", "as-printed"}};
  check_all({{"sandford-robertson energy-conserving defaults",
              spec("sandford-robertson", {{"rho_v", 0.1}, {"epsilon0", 0.5}, {"b", 0.5}, {"c", 0.2}}, ec), 0.4},
             {"sandford-robertson as-printed defaults",
              spec("sandford-robertson", {{"rho_v", 0.1}, {"epsilon0", 0.5}, {"b", 0.5}, {"c", 0.2}}, ap), 0.4},
             {"sandford-robertson energy-conserving c=0.01 b=0.9",
              spec("sandford-robertson", {{"rho_v", 0.1}, {"epsilon0", 0.4}, {"b", 0.9}, {"c", 0.01}}, ec), 0.02},
             {"sandford-robertson as-printed c=0.999 b=0",
              spec("sandford-robertson", {{"rho_v", 0.3}, {"epsilon0", 0.2}, {"b", 0}, {"c", 0.999}}, ap), 1.0},
             {"sandford-robertson energy-conserving c=1e-3 b=0.2",
              spec("sandford-robertson", {{"rho_v", 0}, {"epsilon0", 0.6}, {"b", 0.2}, {"c", 1e-3}}, ec), 0.002}});
}

TEST(CrossCheckEval, CookTorranceVolumetric) {
  check_all({{"cook-torrance-volumetric m=0.1 rho_v=0.2 rho_d=0.1 n=1.5",
              spec("cook-torrance-volumetric", {{"rho_s", 1}, {"m", 0.1}, {"rho_v", 0.2}, {"rho_d", 0.1}, {"n", 1.5}, {"kappa", 0}}), 0.2},
             {"cook-torrance-volumetric m=0.001 n=4+10i",
              spec("cook-torrance-volumetric", {{"rho_s", 1}, {"m", 0.001}, {"rho_v", 0.05}, {"rho_d", 0}, {"n", 4}, {"kappa", 10}}), 0.002}});
}

TEST(CrossCheckEval, MicrofacetCompositions) {
  const std::map<std::string, Real> all{
      {"rho_s", 0.7}, {"rho_v", 0.1}, {"rho_d", 0.05}, {"m", 0.05}, {"sigma_g", 0.03}, {"k", 1e4},
      {"s", 0.08}, {"q", 1.3}, {"c", 0.05}, {"B", 0.2}, {"m_x", 0.05}, {"m_y", 0.3}, {"k_x", 10},
      {"k_y", 1e4}, {"omega", 0.3}, {"tau", 0.7}, {"R0", 0.04}, {"b", 0.4}, {"n", 4}, {"kappa", 10}};
  auto comp = [&](std::string d, std::string f, std::string g, std::string v, std::string p, std::string s) {
    return spec("microfacet", all,
                {{"distribution", d}, {"fresnel", f}, {"geometry", g}, {"volumetric", v}, {"prefactor", p}, {"sigma", s}});
  };
  check_all({{"microfacet eq 75 defaults (beckmann exact cook-torrance bm)",
              comp("beckmann", "exact", "cook-torrance", "beard-maxwell", "1", "cross-section"), 0.1},
             {"microfacet gaussian schlick torrance-sparrow sr-V ward-duer",
              comp("gaussian", "schlick", "torrance-sparrow", "sandford-robertson", "ward-duer", "cross-section"), 0.05},
             {"microfacet cosine-lobe sr-F beard-maxwell-G ashikhmin-shirley",
              comp("cosine-lobe", "sandford-robertson", "beard-maxwell", "none", "ashikhmin-shirley", "none"), 0.02},
             {"microfacet hyper-cauchy none none P=4 no sigma",
              comp("hyper-cauchy", "none", "none", "none", "4", "none"), 0.15},
             {"microfacet trowbridge-reitz exact cook-torrance",
              comp("trowbridge-reitz", "exact", "cook-torrance", "none", "1", "cross-section"), 0.1},
             {"microfacet modified-cauchy exact beard-maxwell bm-V",
              comp("modified-cauchy", "exact", "beard-maxwell", "beard-maxwell", "1", "cross-section"), 0.15},
             {"microfacet beckmann-anisotropic exact cook-torrance",
              comp("beckmann-anisotropic", "exact", "cook-torrance", "none", "1", "cross-section"), 0.1},
             {"microfacet cosine-lobe-anisotropic schlick none",
              comp("cosine-lobe-anisotropic", "schlick", "none", "none", "1", "cross-section"), 0.02}});
}

TEST(CrossCheckEval, CookTorranceQ) {
  check_all({{"cook-torrance-q m=0.3 n=4.0605+12.497i",
              spec("cook-torrance-q", {{"rho_s", 1}, {"m", 0.3}, {"n", 4.0605}, {"kappa", 12.497}}), 0.6},
             {"cook-torrance-q m=0.001 n=0.25+3i", spec("cook-torrance-q", {{"rho_s", 2}, {"m", 0.001}, {"n", 0.25}, {"kappa", 3}}), 0.002},
             {"cook-torrance-q m=1 n=1.4 (kappa=0)", spec("cook-torrance-q", {{"rho_s", 1}, {"m", 1}, {"n", 1.4}, {"kappa", 0}}), 1.0},
             {"cook-torrance-q m=0.05 nk=Ni-Ordal", spec("cook-torrance-q", {{"rho_s", 1}, {"m", 0.05}}, {}, {}, kNi), 0.1}});
}

TEST(CrossCheckEval, Mbk) {
  const std::map<std::string, bool> on{{"renormalize", true}}, off{{"renormalize", false}};
  check_all({{"mbk sigma_s=1 lc=20 n=4.0605+12.497i K",
              spec("mbk", {{"sigma_s_um", 1}, {"lc_um", 20}, {"n", 4.0605}, {"kappa", 12.497}}, {}, on), 0.2, 60},
             {"mbk sigma_s=1 lc=20 n=4.0605+12.497i K=1",
              spec("mbk", {{"sigma_s_um", 1}, {"lc_um", 20}, {"n", 4.0605}, {"kappa", 12.497}}, {}, off), 0.2},
             {"mbk g~1e-4 sigma_s=0.008 lc=10 n=1.4 K",
              spec("mbk", {{"sigma_s_um", 0.008}, {"lc_um", 10}, {"n", 1.4}, {"kappa", 0}}, {}, on), 0.3, 60},
             {"mbk g~2000 sigma_s=11 lc=100 n=4+10i K",
              spec("mbk", {{"sigma_s_um", 11}, {"lc_um", 100}, {"n", 4}, {"kappa", 10}}, {}, on), 0.2, 20},
             {"mbk sigma_s=0.3 lc=300 n=0.25+3i K=1",
              spec("mbk", {{"sigma_s_um", 0.3}, {"lc_um", 300}, {"n", 0.25}, {"kappa", 3}}, {}, off), 0.01},
             {"mbk sigma_s=2 lc=40 nk=Ni-Ordal K",
              spec("mbk", {{"sigma_s_um", 2}, {"lc_um", 40}}, {}, on, kNi), 0.1, 40},
             {"mbk sigma_s=0 (f = 0)", spec("mbk", {{"sigma_s_um", 0}, {"lc_um", 20}, {"n", 4}, {"kappa", 10}}, {}, on), 0.1, 10,
              true, 0}});
}

TEST(CrossCheckEval, MbkPolished) {
  const std::map<std::string, bool> on{{"renormalize", true}}, off{{"renormalize", false}};
  check_all({{"mbk-polished sigma_s=0.071 lc=10 n=4.0605+12.497i K",
              spec("mbk-polished", {{"sigma_s_um", 0.071}, {"lc_um", 10}, {"n", 4.0605}, {"kappa", 12.497}}, {}, on), 0.3},
             {"mbk-polished sigma_s=0.071 lc=10 K=1",
              spec("mbk-polished", {{"sigma_s_um", 0.071}, {"lc_um", 10}, {"n", 4.0605}, {"kappa", 12.497}}, {}, off), 0.3},
             {"mbk-polished lc=1000 n=0.25+3i K (narrow)",
              spec("mbk-polished", {{"sigma_s_um", 0.01}, {"lc_um", 1000}, {"n", 0.25}, {"kappa", 3}}, {}, on), 0.003},
             {"mbk-polished lc=2 n=1.4 K (wide)",
              spec("mbk-polished", {{"sigma_s_um", 0.05}, {"lc_um", 2}, {"n", 1.4}, {"kappa", 0}}, {}, on), 1.0},
             {"mbk-polished nk=Ni-Ordal K", spec("mbk-polished", {{"sigma_s_um", 0.02}, {"lc_um", 30}}, {}, on, kNi), 0.1}});
}

TEST(CrossCheckEval, MbkRough) {
  const std::map<std::string, bool> on{{"renormalize", true}}, off{{"renormalize", false}};
  check_all({{"mbk-rough sigma_s=25 lc=250 n=4.0605+12.497i K",
              spec("mbk-rough", {{"sigma_s_um", 25}, {"lc_um", 250}, {"n", 4.0605}, {"kappa", 12.497}}, {}, on), 0.3},
             {"mbk-rough sigma_s=25 lc=250 K=1",
              spec("mbk-rough", {{"sigma_s_um", 25}, {"lc_um", 250}, {"n", 4.0605}, {"kappa", 12.497}}, {}, off), 0.3},
             {"mbk-rough sigma_s=1 lc=1000 n=4+10i K (narrow)",
              spec("mbk-rough", {{"sigma_s_um", 1}, {"lc_um", 1000}, {"n", 4}, {"kappa", 10}}, {}, on), 0.003},
             {"mbk-rough sigma_s=20 lc=10 n=1.4 K (wide)",
              spec("mbk-rough", {{"sigma_s_um", 20}, {"lc_um", 10}, {"n", 1.4}, {"kappa", 0}}, {}, on), 1.0}});
}

// ---------------------------------------------------------------------------------------
// brdf dhr against the reference's own quadrature of eq 28
// ---------------------------------------------------------------------------------------

void check_dhr(const std::string& label, const RefSpec& sp, double lobe_rad, std::vector<double> theta_i,
               double wavelength_um, double tol, double closed_form_tol = 0) {
  if (!in_catalogue(sp.model)) {
    std::printf("[xcheck] dhr %-54s skipped: model not in brdf eval --help\n", label.c_str());
    return;
  }
  std::vector<Row> rows;
  for (double t : theta_i) rows.push_back({wavelength_um, t, 0, 0, 0});
  Scratch s("xcheck_dhr");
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
    const double lib = std::stod(got[k]);
    const Real ref = reference_dhr(model, wavelength_um, rows[k].ti, lobe_rad, 1e-11L);
    const double rel = static_cast<double>(std::fabs((static_cast<Real>(lib) - ref) / ref));
    worst = std::max(worst, rel);
    EXPECT_LE(rel, tol) << label << ": theta_i " << rows[k].ti << " deg: brdf dhr " << fmt(lib)
                        << ", reference " << fmt(static_cast<double>(ref));
    if (closed_form_tol > 0 && sp.model == "sandford-robertson") {
      // documented: DHR = 1 - epsilon0 F_s(theta_i) with the energy-conserving normalization
      const Real b = sp.num.at("b"), ci = cos_deg(rows[k].ti), si = sin_deg(rows[k].ti);
      const Real Fs = ci * ci / (ci * ci + b * b * si * si) * sandford_robertson_inv_Gs(b, true);
      const Real expect = 1 - sp.num.at("epsilon0") * Fs;
      EXPECT_NEAR(static_cast<double>(ref), static_cast<double>(expect), closed_form_tol * static_cast<double>(expect))
          << label << " theta_i " << rows[k].ti;
    }
  }
  std::printf("[xcheck] dhr %-54s %zu rows, worst rel %.2e\n", label.c_str(), rows.size(), worst);
}

constexpr double kDhrTol = 1e-8;

TEST(CrossCheckDhr, CookTorrance) {
  check_dhr("cook-torrance m=0.1 n=1.5",
            spec("cook-torrance", {{"rho_s", 0.25}, {"m", 0.1}, {"rho_d", 0}, {"n", 1.5}, {"kappa", 0}}), 0.1,
            {0, 30, 60, 80}, 10, kDhrTol);
  check_dhr("cook-torrance m=0.005 n=4+10i (peak ~1e5 1/sr)",
            spec("cook-torrance", {{"rho_s", 0.25}, {"m", 0.005}, {"rho_d", 0.1}, {"n", 4}, {"kappa", 10}}), 0.005,
            {0, 45, 85}, 10, kDhrTol);
}

TEST(CrossCheckDhr, SandfordRobertsonAndBeardMaxwell) {
  check_dhr("sandford-robertson energy-conserving c=0.05",
            spec("sandford-robertson", {{"rho_v", 0.1}, {"epsilon0", 0.5}, {"b", 0.5}, {"c", 0.05}},
                 {{"normalization", "energy-conserving"}}),
            0.05, {0, 45, 80}, 10, kDhrTol, 1e-9);
  check_dhr("beard-maxwell rho_v=0.2 rho_d=0.05 n=0.25+3i",
            spec("beard-maxwell", {{"rho_s", 1}, {"B", 0.1141}, {"s", 0.2051}, {"omega", 0.5}, {"tau", 0.5},
                                   {"rho_v", 0.2}, {"rho_d", 0.05}, {"n", 0.25}, {"kappa", 3}}),
            0.2, {0, 40, 75}, 10, kDhrTol);
}

TEST(CrossCheckDhr, WaveOptics) {
  check_dhr("mbk sigma_s=1 lc=20 n=4.0605+12.497i K",
            spec("mbk", {{"sigma_s_um", 1}, {"lc_um", 20}, {"n", 4.0605}, {"kappa", 12.497}}, {}, {{"renormalize", true}}),
            0.2, {0, 30, 60}, 10, kDhrTol);
  check_dhr("cook-torrance-q m=0.3 n=4+10i", spec("cook-torrance-q", {{"rho_s", 1}, {"m", 0.3}, {"n", 4}, {"kappa", 10}}),
            0.3, {0, 50}, 8, kDhrTol);
}

}  // namespace
}  // namespace brdf::xcheck
