// Writes the seed correction files of tests/fuzz/corpus/lut_file (and the hand-built regression
// input of tests/fuzz/regressions/lut_file): small, complete tables that exercise every section
// kind, plus edge cases derived from them. Usage: fuzz_make_lut_seeds CORPUS_DIR REGRESSION_DIR
// (built with BRDF_FUZZ=ON; the files it writes are committed, so CI never runs it).
//
// Tables: 1 or 2 monochromatic bands (fwhm 0) at 8 and 11 um, brightness tables over 250..350 K
// at 8 segments per octave (segment_shift 20), a Lambertian paint, a glossy material with a
// rank-1 solar table on 4 x 5 x 3 nodes and an emissivity table, and a material whose solar term
// is dropped. Planck (eq 23) and its inverse (eq 5) in long double.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "lut/format/bytes.h"
#include "lut/format/lut_file.h"
#include "lut/runtime/correction_table.h"

namespace {

using namespace brdf;

constexpr long double kH = 6.62607015e-34L, kC = 299792458.0L, kK = 1.380649e-23L;

// eq 23: W m^-2 sr^-1 um^-1 for lambda in um.
double planck(double lambda_um, double T_K) {
  const long double l = static_cast<long double>(lambda_um) * 1e-6L;
  return static_cast<double>(2 * kH * kC * kC / (l * l * l * l * l) /
                             std::expm1(kH * kC / (l * kK * static_cast<long double>(T_K))) *
                             1e-6L);
}

// eq 5: brightness temperature of radiance L (same units).
double brightness_K(double lambda_um, double L) {
  const long double l = static_cast<long double>(lambda_um) * 1e-6L;
  const long double c1 = 2 * kH * kC * kC / (l * l * l * l * l) * 1e-6L;
  return static_cast<double>(kH * kC / (kK * l) / std::log1p(c1 / static_cast<long double>(L)));
}

constexpr double kDeg = 3.14159265358979323846 / 180.0;

rt::CorrectionTable base_table(const std::vector<double>& centres_um) {
  rt::CorrectionTable t;
  const auto nb = static_cast<std::uint32_t>(centres_um.size());
  t.center_um = centres_um;
  t.fwhm_um.assign(nb, 0.0);
  t.theta_i_lo = 20 * kDeg;
  t.theta_i_hi = 50 * kDeg;
  t.theta_s_lo = 0;
  t.theta_s_hi = 30 * kDeg;
  t.glint_threshold = 0.1;
  std::vector<double> atm;
  for (std::uint32_t b = 0; b < nb; ++b) atm.insert(atm.end(), {0.9, 0.4, 3.0, 0.5, 40.0});
  t.atmosphere = rt::ScaledColumns::encode(nb, rt::kAtmosphereColumns, atm);
  t.bt.segment_shift = 20;
  t.bt.t_lo_K = 250;
  t.bt.t_hi_K = 350;
  for (std::uint32_t b = 0; b < nb; ++b) {
    std::uint32_t first = 0, count = 0;
    rt::bt_node_range(static_cast<float>(planck(centres_um[b], 250)),
                      static_cast<float>(planck(centres_um[b], 350)), t.bt.segment_shift, &first,
                      &count);
    t.bt.first.push_back(first);
    t.bt.count.push_back(count);
    t.bt.offset.push_back(static_cast<std::uint32_t>(t.bt.values.size()));
    for (std::uint32_t j = 0; j < count; ++j) {
      const double L = static_cast<double>(rt::bt_node_radiance(t.bt, b, j));
      t.bt.values.push_back(
          static_cast<std::uint32_t>(std::llround(brightness_K(centres_um[b], L) * 65536.0)));
    }
  }
  return t;
}

rt::MaterialTable lambertian(std::uint32_t nb) {
  rt::MaterialTable m;
  m.name = "paint";
  m.solar = rt::SolarKind::kLambertian;
  m.lambertian =
      rt::ScaledColumns::encode(1, nb, std::vector<double>(nb, 0.5 * 0.08 / 3.141592653589793));
  m.eps = rt::ScaledColumns::encode(1, nb, std::vector<double>(nb, 0.92));
  return m;
}

// A glossy material: log2 solar term -8 (a^2 + b^2) + offset 1, rank 1, on axes of n_i x n_a x n_b
// nodes covering the domain of `t`; basis rows as given (normally n_i * n_a * n_b).
rt::MaterialTable gloss(const rt::CorrectionTable& t, std::uint32_t n_i, std::uint32_t n_a,
                        std::uint32_t n_b, std::uint32_t basis_rows) {
  const std::uint32_t nb = t.bands();
  rt::MaterialTable m;
  m.name = "gloss";
  m.solar = rt::SolarKind::kTable;
  const double s = std::sin(t.theta_s_hi);
  m.axis_theta_i = {t.theta_i_lo, t.theta_i_hi, n_i};
  m.axis_a = {std::sin(t.theta_i_lo) - s, std::sin(t.theta_i_hi) + s, n_a};
  m.axis_b = {0, s, n_b};
  std::vector<double> basis;
  for (std::uint32_t r = 0; r < basis_rows; ++r) {
    const std::uint32_t k = r % n_b, j = (r / n_b) % n_a;
    const double a = m.axis_a.node(j), b = m.axis_b.node(k);
    basis.push_back(-8.0 * (a * a + b * b));
  }
  m.basis = rt::ScaledColumns::encode(basis_rows, 1, basis);
  m.weights = rt::ScaledColumns::encode(1, nb, std::vector<double>(nb, 1.0));
  m.offset = rt::ScaledColumns::encode(1, nb, std::vector<double>(nb, 1.0));
  m.floor_radiance = 1e-8;
  m.emissivity = rt::EmissivityKind::kTable;
  m.axis_theta_s = {0, t.theta_s_hi, 4};
  std::vector<double> eps;
  for (std::uint32_t r = 0; r < 4; ++r)
    for (std::uint32_t b = 0; b < nb; ++b) eps.push_back(0.03 + 0.02 * m.axis_theta_s.node(r));
  m.eps = rt::ScaledColumns::encode(4, nb, eps);
  return m;
}

rt::MaterialTable dropped(std::uint32_t nb) {
  rt::MaterialTable m;
  m.name = "dropped";
  m.solar = rt::SolarKind::kNone;
  m.eps = rt::ScaledColumns::encode(1, nb, std::vector<double>(nb, 0.9));
  return m;
}

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!f) {
    std::fprintf(stderr, "cannot write %s\n", path.c_str());
    std::exit(1);
  }
  std::printf("%s (%zu bytes)\n", path.c_str(), bytes.size());
}

std::vector<std::uint8_t> serialize(const rt::CorrectionTable& t) {
  lut::FileWriter w = rt::table_writer(t);
  w.add_text("PROV.SCENE", "name = \"fuzz-seed\"\n");
  return w.serialize();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR REGRESSION_DIR\n", argv[0]);
    return 2;
  }
  const std::string corpus = argv[1], regressions = argv[2];

  rt::CorrectionTable one = base_table({10.0});
  one.materials.push_back(lambertian(1));
  const std::vector<std::uint8_t> one_bytes = serialize(one);
  write_bytes(corpus + "/ok-one-band-lambertian.lut", one_bytes);

  rt::CorrectionTable three = base_table({8.0, 11.0});
  three.materials.push_back(lambertian(2));
  three.materials.push_back(gloss(three, 4, 5, 3, 4 * 5 * 3));
  three.materials.push_back(dropped(2));
  const std::vector<std::uint8_t> three_bytes = serialize(three);
  write_bytes(corpus + "/ok-three-materials.lut", three_bytes);

  // Edge cases for the container: no sections at all, a truncated file, a flipped payload bit.
  write_bytes(corpus + "/bad-empty-container.lut", lut::FileWriter().serialize());
  write_bytes(
      corpus + "/bad-truncated.lut",
      std::vector<std::uint8_t>(one_bytes.begin(), one_bytes.begin() + one_bytes.size() / 2));
  std::vector<std::uint8_t> flipped = three_bytes;
  flipped[flipped.size() - 9] ^= 0x10;
  write_bytes(corpus + "/bad-checksum.lut", flipped);

  // Regression: solar-table axes whose node count n_i * n_a * n_b = 1300 * 2501 * 1321
  // = 2^32 + 4 wraps to 4 in validate_table's 32-bit row count, so a 4-row basis passes while the
  // kernel indexes rows up to 2^32.
  rt::CorrectionTable wrap = base_table({10.0});
  wrap.materials.push_back(gloss(wrap, 1300, 2501, 1321, 4));
  lut::FileWriter w;
  try {
    w = rt::table_writer(wrap);
  } catch (const lut::FormatError& e) {
    std::printf("regression input refused by validate_table (fixed): %s\n", e.what());
    return 0;
  }
  write_bytes(regressions + "/basis-node-count-wraps-uint32.lut", w.serialize());
  return 0;
}
