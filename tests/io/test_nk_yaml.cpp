// refractiveindex.info YAML reader (lut/io/nk_yaml.h).
//
// References: the repository's nk files (data/nk/) read in place and their check table
// (data/nk/check-values.csv: linear interpolation / formula values printed to 6
// significant digits); the dispersion formulas 1-9 as the database's "Dispersion formulas"
// document defines them (data/nk/README.md), evaluated by hand below; published
// indices of fused silica and air.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include "lut/io/csv.h"
#include "lut/io/nk_yaml.h"
#include "lut/physics/errors.h"

namespace brdf::io {
namespace {

using phys::InputError;

const std::string kNkDir = std::string(BRDF_DATA_DIR) + "/nk";
std::string nk_path(const std::string& file) { return kNkDir + "/" + file; }

// Half a unit in the 6th significant digit of a value printed with 6 significant digits: the
// largest difference rounding can leave (relative <= 5e-6). The factor 1 + 1e-9 admits a true
// value that sits exactly on a rounding tie.
double six_digit_tolerance(double printed) {
  return 0.5 * std::pow(10.0, std::floor(std::log10(std::fabs(printed))) - 5.0) * (1.0 + 1e-9);
}

// The message of the InputError that `f` throws ("<no InputError>" if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) { return e.what(); }
  return "<no InputError>";
}

std::string parse_error(const std::string& text) {
  return error_of([&] { parse_nk_yaml(text, "t.yml"); });
}

// A file with one `tabulated nk` block; data line L is file line 5 + L.
std::string nk_file(const std::string& rows) {
  return "REFERENCES: |\n    test\nDATA:\n  - type: tabulated nk\n    data: |\n" + rows;
}

// A file with one formula block; the block starts on file line 2.
std::string formula_file(int type, const std::string& range, const std::string& coefficients) {
  return "DATA:\n  - type: formula " + std::to_string(type) + "\n    wavelength_range: " + range +
         "\n    coefficients: " + coefficients + "\n";
}

double formula_n(int type, const std::string& range, const std::string& coefficients,
                 double wavelength_um) {
  const NkFile f = parse_nk_yaml(formula_file(type, range, coefficients), "formula.yml");
  EXPECT_FALSE(f.has_k);
  EXPECT_EQ(f.index.kappa(wavelength_um), 0.0);
  return f.index.n(wavelength_um);
}

// Relative agreement of two evaluations of the same expression in double: a few ulp.
constexpr double kFormulaRelTol = 1e-13;

// ---------------------------------------------------------------------------------------
// The repository's nk files, against check-values.csv.

TEST(NkYamlSharedFiles, EveryFileReadsAndIsInTheCheckTable) {
  const CsvTable check = read_csv(nk_path("check-values.csv"));
  std::set<std::string> listed;
  for (size_t r = 0; r < check.rows.size(); ++r)
    listed.insert(check.rows[r][check.require("file")]);

  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kNkDir)) {
    if (entry.path().extension() != ".yml") continue;
    ++files;
    const std::string name = entry.path().filename().string();
    SCOPED_TRACE(name);
    EXPECT_EQ(listed.count(name), 1u) << "not in check-values.csv";
    const NkFile f = read_nk_file(entry.path().string());
    EXPECT_FALSE(f.references.empty());
    EXPECT_FALSE(f.index.is_constant());
    EXPECT_LT(f.index.min_wavelength_um(), f.index.max_wavelength_um());
  }
  EXPECT_EQ(files, 18);  // the table in data/nk/README.md
  EXPECT_EQ(listed.size(), 18u);
}

// Reference: check-values.csv, 6 significant digits; empty cells: out_of_range -> InputError,
// absent k -> kappa = 0.
TEST(NkYamlSharedFiles, MatchTheCheckTableToSixSignificantDigits) {
  const CsvTable check = read_csv(nk_path("check-values.csv"));
  const size_t c_file = check.require("file"), c_wl = check.require("wavelength_um"),
               c_n = check.require("n"), c_k = check.require("k"), c_ns = check.require("n_source"),
               c_ks = check.require("k_source");
  std::map<std::string, NkFile> files;
  int compared = 0, refused = 0;
  for (size_t r = 0; r < check.rows.size(); ++r) {
    const auto& row = check.rows[r];
    const std::string& name = row[c_file];
    if (!files.count(name)) files.emplace(name, read_nk_file(nk_path(name)));
    const NkFile& f = files.at(name);
    const double wl = check.number(r, c_wl);
    SCOPED_TRACE(check.where(r) + " " + name + " at " + row[c_wl] + " um");

    if (row[c_ns] == "out_of_range") {
      EXPECT_TRUE(row[c_n].empty());
      EXPECT_THROW(f.index.at(wl), InputError);
      ++refused;
      continue;
    }
    ASSERT_FALSE(row[c_n].empty());
    const std::complex<double> index = f.index.at(wl);
    const double n_printed = check.number(r, c_n);
    EXPECT_NEAR(index.real(), n_printed, six_digit_tolerance(n_printed));
    if (row[c_ns] != "tabulated") {
      EXPECT_EQ(f.n_type, row[c_ns]);  // "formula N"
    }
    if (row[c_ks] == "absent") {
      EXPECT_TRUE(row[c_k].empty());
      EXPECT_FALSE(f.has_k);
      EXPECT_EQ(index.imag(), 0.0);
    } else {
      ASSERT_EQ(row[c_ks], "tabulated");
      EXPECT_TRUE(f.has_k);
      const double k_printed = check.number(r, c_k);
      EXPECT_NEAR(index.imag(), k_printed, six_digit_tolerance(k_printed));
    }
    ++compared;
  }
  EXPECT_EQ(compared + refused, 126);  // 18 files x 7 wavelengths
  EXPECT_EQ(refused, 13);              // Ni-Rakic-BB 3, Ni-Rakic-LD 3, Malitson 2, Popova 5
}

// Reference: README / check table, Ni (Rakic 1998 Brendel-Bormann) at the 3.39 um HeNe line:
// 4.06049 + 12.4964i (quoted in the literature as 4.06 + 12.5i). Tolerance: 6 digits.
TEST(NkYamlSharedFiles, NickelRakicBBAt3p39um) {
  const phys::RefractiveIndex ni = read_nk_yaml(nk_path("Ni-Rakic-BB.yml"));
  const std::complex<double> index = ni.at(3.39);
  EXPECT_NEAR(index.real(), 4.06049, six_digit_tolerance(4.06049));
  EXPECT_NEAR(index.imag(), 12.4964, six_digit_tolerance(12.4964));
  // The curve ends at 6.1992 um; the LWIR band is refused, not extrapolated.
  EXPECT_EQ(
      error_of([&] { ni.at(8.0); }),
      nk_path("Ni-Rakic-BB.yml") +
          ": wavelength 8 um is outside the data range [0.24797, 6.1992] um (no extrapolation)");
}

// Malitson fused silica, formula 1. References: published n_d = 1.45846 at 0.58756 um
// (Malitson 1965), tolerance 3e-5 (the 5th decimal); the check table for 3.39-6.4 um. The
// formula has a pole at C7 = 9.896 um and must never be evaluated outside 0.21-6.7 um.
TEST(NkYamlSharedFiles, MalitsonFormula1StaysInsideItsRange) {
  const std::string path = nk_path("SiO2-Malitson.yml");
  const NkFile f = read_nk_file(path);
  EXPECT_EQ(f.n_type, "formula 1");
  EXPECT_FALSE(f.has_k);
  EXPECT_EQ(f.comments,
            "Fused silica, 20 \xC2\xB0"
            "C\n");
  ASSERT_TRUE(f.temperature_K.has_value());
  EXPECT_EQ(*f.temperature_K, 293.0);
  EXPECT_NEAR(f.index.n(0.5875618), 1.45846, 3e-5);
  EXPECT_EQ(f.index.min_wavelength_um(), 0.21);
  EXPECT_EQ(f.index.max_wavelength_um(), 6.7);
  EXPECT_NO_THROW(f.index.at(0.21));
  EXPECT_NO_THROW(f.index.at(6.7));
  const std::string range = " um is outside the data range [0.21, 6.7] um (no extrapolation)";
  EXPECT_EQ(error_of([&] { f.index.at(6.7000001); }), path + ": wavelength 6.7" + range);
  EXPECT_EQ(error_of([&] { f.index.at(0.2); }), path + ": wavelength 0.2" + range);
  EXPECT_EQ(error_of([&] { f.index.at(8.0); }), path + ": wavelength 8" + range);
  EXPECT_EQ(error_of([&] { f.index.at(9.896161); }), path + ": wavelength 9.89616" + range);
  EXPECT_EQ(error_of([&] { f.index.at(10.6); }), path + ": wavelength 10.6" + range);
}

// SCHOTT IRG 22: formula 2 for n on 1-12 um, tabulated k on 0.8-15.5 um; the index is defined
// on the overlap only. PROPERTIES (with its `formula A`) is ignored. Reference: the k rows of
// the file itself at tabulated wavelengths (exact), and the check table.
TEST(NkYamlSharedFiles, Irg22Formula2WithTabulatedK) {
  const std::string path = nk_path("IRG22-Schott.yml");
  const NkFile f = read_nk_file(path);
  EXPECT_EQ(f.n_type, "formula 2");
  EXPECT_TRUE(f.has_k);
  EXPECT_EQ(f.index.min_wavelength_um(), 1.0);
  EXPECT_EQ(f.index.max_wavelength_um(), 12.0);
  EXPECT_EQ(f.index.kappa(8.0), 3.1315e-06);
  EXPECT_EQ(f.index.kappa(12.0), 8.7023e-05);
  // Halfway between the 10.0 and 10.5 um rows: the mean of 9.6071e-07 and 1.8588e-06.
  EXPECT_NEAR(f.index.kappa(10.25), 0.5 * (9.6071e-07 + 1.8588e-06), 1e-22);
  const std::string range = " um is outside the data range [1, 12] um (no extrapolation)";
  EXPECT_EQ(error_of([&] { f.index.at(0.9); }), path + ": wavelength 0.9" + range);
  EXPECT_EQ(error_of([&] { f.index.at(12.5); }), path + ": wavelength 12.5" + range);
}

// Ag-Yang repeats six wavelengths with identical rows; wavelengths never decrease.
// Reference: the file's rows (exact at the repeated wavelengths).
TEST(NkYamlSharedFiles, AgYangRepeatedWavelengthsAreAccepted) {
  const phys::RefractiveIndex ag = read_nk_yaml(nk_path("Ag-Yang.yml"));
  EXPECT_EQ(ag.at(1.32), std::complex<double>(0.1897, 9.243));
  EXPECT_EQ(ag.at(1.97), std::complex<double>(0.4127, 13.92));
  // Linear between the 1.320 and 1.328 um rows, 1/4 of the way.
  EXPECT_NEAR(ag.n(1.322), 0.1897 + 0.25 * (0.1919 - 0.1897), 1e-15);
  EXPECT_NEAR(ag.kappa(1.322), 9.243 + 0.25 * (9.302 - 9.243), 1e-13);
}

// Segelstein water reaches 1e7 um (10 m) in E notation. Reference: the file's last row.
TEST(NkYamlSharedFiles, SegelsteinReachesTenMetres) {
  const NkFile f = read_nk_file(nk_path("H2O-Segelstein.yml"));
  EXPECT_EQ(f.index.max_wavelength_um(), 1.0e7);
  EXPECT_EQ(f.index.min_wavelength_um(), 3.3962528e-02);
  EXPECT_EQ(f.index.at(1.0e7), std::complex<double>(8.8486, 6.9309081e-03));
  ASSERT_TRUE(f.temperature_K.has_value());
  EXPECT_EQ(*f.temperature_K, 298.0);
}

TEST(NkYamlSharedFiles, ReferencesTextIsKept) {
  const NkFile f = read_nk_file(nk_path("Ni-Ordal.yml"));
  EXPECT_EQ(f.references.rfind(
                "M. A. Ordal, R. J. Bell, R. W. Alexander, L. L. Long, M. R. Querry.\n", 0),
            0u);
  EXPECT_NE(f.references.find("https://doi.org/10.1364/AO.26.000744"), std::string::npos);
  EXPECT_EQ(f.comments, "");
  EXPECT_FALSE(f.temperature_K.has_value());
  EXPECT_EQ(f.n_type, "tabulated nk");
}

// ---------------------------------------------------------------------------------------
// Formulas 1-9, each against the definition in the database's formula document, evaluated
// by hand with literal coefficients. Tolerance kFormulaRelTol (a few ulp).

TEST(NkYamlFormulas, Formula1Sellmeier) {
  // n^2 - 1 = C1 + C2 l^2/(l^2 - C3^2) + C4 l^2/(l^2 - C5^2), l = 1.5
  const double expected =
      std::sqrt(1.0 + 0.2 + 1.1 * 2.25 / (2.25 - 0.09) + 0.5 * 2.25 / (2.25 - 6.25));
  EXPECT_NEAR(formula_n(1, "0.5 2", "0.2 1.1 0.3 0.5 2.5", 1.5), expected,
              kFormulaRelTol * expected);
}

TEST(NkYamlFormulas, Formula2SellmeierWithSquaredPoles) {
  // Same physics as formula 1 with C3, C5 given as squares: identical n.
  const double expected =
      std::sqrt(1.0 + 0.2 + 1.1 * 2.25 / (2.25 - 0.09) + 0.5 * 2.25 / (2.25 - 6.25));
  EXPECT_NEAR(formula_n(2, "0.5 2", "0.2 1.1 0.09 0.5 6.25", 1.5), expected,
              kFormulaRelTol * expected);
}

TEST(NkYamlFormulas, Formula3Polynomial) {
  // n^2 = C1 + C2 l^C3 + C4 l^C5 = 2 + 0.5 * 2^2 - 2^-2 = 3.75 at l = 2
  EXPECT_NEAR(formula_n(3, "1 3", "2.0 0.5 2 -1 -2", 2.0), std::sqrt(3.75), kFormulaRelTol * 2.0);
}

TEST(NkYamlFormulas, Formula4RefractiveIndexInfo) {
  // n^2 = C1 + C2 l^C3/(l^2 - C4^C5) + C6 l^C7/(l^2 - C8^C9) + C10 l^C11, l = 2:
  // C4^C5 = 0.3^2 = 0.09, C8^C9 = 20^1 = 20.
  const double expected =
      std::sqrt(1.0 + 0.5 * 4.0 / (4.0 - 0.09) + 0.2 * 4.0 / (4.0 - 20.0) + 0.001 * 4.0);
  EXPECT_NEAR(formula_n(4, "1 3", "1 0.5 2 0.3 2 0.2 2 20 1 0.001 2", 2.0), expected,
              kFormulaRelTol * expected);
}

TEST(NkYamlFormulas, Formula5Cauchy) {
  // n = C1 + C2 l^C3 + C4 l^C5 = 1.5 + 0.004 * 0.5^-2 + 0.0001 * 0.5^-4 = 1.5176 at l = 0.5
  EXPECT_NEAR(formula_n(5, "0.4 1", "1.5 0.004 -2 0.0001 -4", 0.5), 1.5176,
              kFormulaRelTol * 1.5176);
}

// Ciddor (1996) standard air in the database's formula 6 form. References: hand evaluation;
// and the published n(589 nm) = 1.000277 of dry air at 15 C, 101.325 kPa (CRC Handbook),
// tolerance 1e-6 (its last printed digit).
TEST(NkYamlFormulas, Formula6GasesIsCiddorAir) {
  const double l = 0.5876, inv_l2 = 1.0 / (l * l);
  const double expected = 1.0 + 0.05792105 / (238.0185 - inv_l2) + 0.00167917 / (57.362 - inv_l2);
  const double n = formula_n(6, "0.23 1.69", "0 0.05792105 238.0185 0.00167917 57.362", l);
  EXPECT_NEAR(n, expected, kFormulaRelTol);
  EXPECT_NEAR(n, 1.000277, 1e-6);
}

TEST(NkYamlFormulas, Formula7Herzberger) {
  // n = C1 + C2 L + C3 L^2 + C4 l^2 + C5 l^4 + C6 l^6, L = 1/(l^2 - 0.028), l = 4
  const double L = 1.0 / (16.0 - 0.028);
  const double expected = 3.4 + 0.1 * L + 0.01 * L * L - 1e-5 * 16.0 + 2e-7 * 256.0 - 1e-9 * 4096.0;
  EXPECT_NEAR(formula_n(7, "2 10", "3.4 0.1 0.01 -1e-5 2e-7 -1e-9", 4.0), expected,
              kFormulaRelTol * expected);
}

TEST(NkYamlFormulas, Formula8Retro) {
  // (n^2 - 1)/(n^2 + 2) = r = C1 + C2 l^2/(l^2 - C3) + C4 l^2, l = 1; n^2 = (1 + 2r)/(1 - r)
  const double r = 0.2 + 0.1 / (1.0 - 0.01) - 0.001;
  const double expected = std::sqrt((1.0 + 2.0 * r) / (1.0 - r));
  EXPECT_NEAR(formula_n(8, "0.5 2", "0.2 0.1 0.01 -0.001", 1.0), expected,
              kFormulaRelTol * expected);
  // The defining relation holds for the returned n.
  const double n2 = expected * expected;
  EXPECT_NEAR((n2 - 1.0) / (n2 + 2.0), r, 1e-15);
}

TEST(NkYamlFormulas, Formula9Exotic) {
  // n^2 = C1 + C2/(l^2 - C3) + C4 (l - C5)/((l - C5)^2 + C6), l = 2
  const double expected = std::sqrt(2.0 + 0.5 / (4.0 - 0.04) + 0.1 * (2.0 - 3.0) / (1.0 + 0.25));
  EXPECT_NEAR(formula_n(9, "1 5", "2 0.5 0.04 0.1 3 0.25", 2.0), expected,
              kFormulaRelTol * expected);
}

// Missing trailing coefficients count as 0 (nkexplorer.py): formula 5 with C1, C2 only is
// n = C1 + C2 l^0 = C1 + C2; formula 1 with C1 only is n = sqrt(1 + C1).
TEST(NkYamlFormulas, MissingTrailingCoefficientsAreZero) {
  EXPECT_EQ(formula_n(5, "1 2", "1.5 0.01", 1.7), 1.51);
  EXPECT_NEAR(formula_n(1, "1 2", "1.25", 1.3), 1.5, 1e-15);
  // Zero padding beyond the formula's last coefficient is harmless.
  EXPECT_NEAR(formula_n(8, "0.5 2", "0.2 0.1 0.01 -0.001 0 0", 1.0),
              formula_n(8, "0.5 2", "0.2 0.1 0.01 -0.001", 1.0), 0.0);
}

// A formula read as a YAML list instead of a string is the same formula.
TEST(NkYamlFormulas, CoefficientsAsYamlList) {
  EXPECT_EQ(formula_n(5, "[1, 2]", "[1.5, 0.01]", 1.7), 1.51);
}

// ---------------------------------------------------------------------------------------
// Tabulated blocks.

// Repeated wavelengths with different values: a step. The documented rule of
// RefractiveIndex is that the later row holds at the repeated wavelength and to its right;
// from the left the data approach the earlier row. Reference: the rows (linear by hand).
TEST(NkYamlTabulated, RepeatedWavelengthIsAStepTakingTheLaterRow) {
  const NkFile f = parse_nk_yaml(nk_file("        1 1.5 0.1\n        2 1.6 0.2\n"
                                         "        2 1.8 0.4\n        3 2.0 0.6\n"),
                                 "step.yml");
  EXPECT_EQ(f.index.at(2.0), std::complex<double>(1.8, 0.4));
  EXPECT_NEAR(f.index.n(1.5), 1.55, 1e-15);
  EXPECT_NEAR(f.index.n(1.999999), 1.6, 1e-6);
  EXPECT_NEAR(f.index.n(2.5), 1.9, 1e-15);
  EXPECT_NEAR(f.index.kappa(2.5), 0.5, 1e-15);
  EXPECT_EQ(f.index.at(3.0), std::complex<double>(2.0, 0.6));
}

// Separate `tabulated n` and `tabulated k` blocks on different grids combine; the index is
// defined on their overlap. Reference: linear interpolation by hand.
TEST(NkYamlTabulated, SeparateNAndKBlocksCombineOnTheirOverlap) {
  const std::string text =
      "REFERENCES: x\nDATA:\n"
      "  - type: tabulated n\n    data: |\n        1 1.40\n        3 1.60\n        5 1.30\n"
      "  - type: tabulated k\n    data: |\n        2 0.0\n        6 0.8\n";
  const NkFile f = parse_nk_yaml(text, "nk.yml");
  EXPECT_EQ(f.n_type, "tabulated n");
  EXPECT_TRUE(f.has_k);
  EXPECT_EQ(f.index.min_wavelength_um(), 2.0);
  EXPECT_EQ(f.index.max_wavelength_um(), 5.0);
  EXPECT_NEAR(f.index.n(2.0), 1.5, 1e-15);
  EXPECT_NEAR(f.index.kappa(4.0), 0.4, 1e-15);
  EXPECT_NEAR(f.index.n(4.0), 1.45, 1e-15);
  EXPECT_THROW(f.index.at(1.5), InputError);
  EXPECT_THROW(f.index.at(5.5), InputError);
}

// `tabulated n` alone: a transparent dielectric, kappa = 0. Also: CRLF line ends, tabs,
// E notation and a leading '+'.
TEST(NkYamlTabulated, TabulatedNAloneHasZeroKappa) {
  const NkFile f = parse_nk_yaml(
      "DATA:\r\n  - type: tabulated n\r\n    data: |\r\n        1.0E+00\t+1.5\r\n        2.0e0 "
      "1.7\r\n",
      "n.yml");
  EXPECT_FALSE(f.has_k);
  EXPECT_EQ(f.index.at(1.5), std::complex<double>(1.6, 0.0));
  EXPECT_EQ(f.references, "");
}

// ---------------------------------------------------------------------------------------
// Malformed input: each message exactly.

TEST(NkYamlErrors, UnreadableFile) {
  EXPECT_EQ(error_of([] { read_nk_file("/nonexistent-dir/none.yml"); }),
            "/nonexistent-dir/none.yml: cannot open (No such file or directory)");
  EXPECT_EQ(error_of([] { read_nk_yaml(kNkDir); }), kNkDir + ": cannot read (Is a directory)");
}

TEST(NkYamlErrors, NotYamlOrNotAnNkFile) {
  EXPECT_EQ(parse_error("DATA: [1, 2\n"),
            "t.yml:2:1: not valid YAML: end of sequence flow not found");
  EXPECT_EQ(parse_error("DATA:\n  - type: tabulated nk\n   data: x\n"),
            "t.yml:3:4: not valid YAML: end of sequence not found");
  EXPECT_EQ(parse_error(""),
            "t.yml: empty file (expected a refractiveindex.info YAML file with a DATA list)");
  EXPECT_EQ(parse_error("# only a comment\n"),
            "t.yml: empty file (expected a refractiveindex.info YAML file with a DATA list)");
  EXPECT_EQ(parse_error("just some text\n"),
            "t.yml: not a refractiveindex.info file (the top level is not a mapping)");
  EXPECT_EQ(parse_error("- 1\n- 2\n"),
            "t.yml: not a refractiveindex.info file (the top level is not a mapping)");
}

TEST(NkYamlErrors, DataMissingOrNotAList) {
  EXPECT_EQ(parse_error("REFERENCES: x\n"),
            "t.yml: no DATA (the list of tabulated or formula n, k blocks)");
  EXPECT_EQ(parse_error("REFERENCES: x\nDATA: 5\n"), "t.yml:2: DATA is not a list");
  EXPECT_EQ(parse_error("REFERENCES: x\nDATA: []\n"), "t.yml:2: DATA list is empty");
  EXPECT_EQ(parse_error("DATA: []\nREFERENCES: x\nDATA: []\n"),
            "t.yml:3: key 'DATA' appears twice");
  EXPECT_EQ(parse_error("REFERENCES:\n  - a\nDATA: []\n"), "t.yml:2: REFERENCES is not text");
}

TEST(NkYamlErrors, BadBlocks) {
  EXPECT_EQ(parse_error("DATA:\n  - type: tabulated n2\n    data: |\n        1 2\n"),
            "t.yml:2: DATA block 1: unknown type 'tabulated n2' (known: tabulated nk, "
            "tabulated n, tabulated k, formula 1 to formula 9)");
  EXPECT_EQ(parse_error("DATA:\n  - type: formula 10\n"),
            "t.yml:2: DATA block 1: unknown type 'formula 10' (known: tabulated nk, "
            "tabulated n, tabulated k, formula 1 to formula 9)");
  EXPECT_EQ(parse_error("DATA:\n  - data: |\n        1 2 3\n"),
            "t.yml:2: DATA block 1 has no type");
  EXPECT_EQ(parse_error("DATA:\n  - tabulated nk\n"),
            "t.yml:2: DATA block 1 is not a mapping with a type");
  EXPECT_EQ(parse_error("DATA:\n  - type: tabulated nk\n"),
            "t.yml:2: DATA block 1 (tabulated nk) has no data");
  EXPECT_EQ(parse_error("DATA:\n  - type: tabulated k\n    data: [1, 2]\n"),
            "t.yml:3: DATA block 1 (tabulated k): data is not a text block of rows");
  EXPECT_EQ(parse_error("DATA:\n  - type: tabulated nk\n    data: \"\"\n"),
            "t.yml:2: DATA block 1 (tabulated nk): no data rows");
}

TEST(NkYamlErrors, MalformedRowsNameTheDataLineAndFileLine) {
  EXPECT_EQ(parse_error(nk_file("        1.0 2.0 3.0\n        2.0 2.5\n")),
            "t.yml:7: DATA block 1 (tabulated nk), data line 2: expected 3 numbers "
            "(wavelength_um n k), found 2");
  EXPECT_EQ(parse_error(nk_file("        1.0 2.0 3.0 4.0\n")),
            "t.yml:6: DATA block 1 (tabulated nk), data line 1: expected 3 numbers "
            "(wavelength_um n k), found 4");
  EXPECT_EQ(parse_error(nk_file("        1.0 2.0 abc\n")),
            "t.yml:6: DATA block 1 (tabulated nk), data line 1: 'abc' is not a number");
  EXPECT_EQ(parse_error(nk_file("        1.0 2.0 1,5\n")),
            "t.yml:6: DATA block 1 (tabulated nk), data line 1: '1,5' is not a number");
  EXPECT_EQ(parse_error(nk_file("        1.0 nan 3\n")),
            "t.yml:6: DATA block 1 (tabulated nk), data line 1: 'nan' is not a finite number");
  EXPECT_EQ(parse_error(nk_file("        1.0 2 1e999\n")),
            "t.yml:6: DATA block 1 (tabulated nk), data line 1: '1e999' is not a finite number");
  // A blank line inside the block still counts as a line.
  EXPECT_EQ(parse_error(nk_file("        1 2 3\n\n        2 2 x\n")),
            "t.yml:8: DATA block 1 (tabulated nk), data line 3: 'x' is not a number");
  // Second block: its own data lines, file line from its position.
  EXPECT_EQ(parse_error("DATA:\n  - type: tabulated n\n    data: |\n        1 1.5\n"
                        "  - type: tabulated k\n    data: |\n        1 0\n        2\n"),
            "t.yml:8: DATA block 2 (tabulated k), data line 2: expected 2 numbers "
            "(wavelength_um k), found 1");
  // A quoted (not literal) block: the file line is not known, the data line is.
  EXPECT_EQ(parse_error("DATA:\n  - type: tabulated n\n    data: \"1 1.5\\n2\"\n"),
            "t.yml: DATA block 1 (tabulated n), data line 2: expected 2 numbers "
            "(wavelength_um n), found 1");
}

TEST(NkYamlErrors, UnphysicalRows) {
  EXPECT_EQ(parse_error(nk_file("        1.0 2 3\n        2.0 2 3\n        1.5 2 3\n")),
            "t.yml:8: DATA block 1 (tabulated nk), data line 3: wavelength 1.5 um is less "
            "than 2.0 um on data line 2 (wavelengths must not decrease)");
  EXPECT_EQ(parse_error(nk_file("        1.0 2 3\n        2.0 2 -0.01\n")),
            "t.yml:7: DATA block 1 (tabulated nk), data line 2: k = -0.01 is negative "
            "(kappa >= 0 in the n + i*kappa convention)");
  EXPECT_EQ(parse_error(nk_file("        1.0 0 3\n")),
            "t.yml:6: DATA block 1 (tabulated nk), data line 1: n = 0 is not positive");
  EXPECT_EQ(parse_error(nk_file("        0 2 3\n")),
            "t.yml:6: DATA block 1 (tabulated nk), data line 1: wavelength 0 um is not positive");
  EXPECT_EQ(parse_error(nk_file("        -1 2 3\n")),
            "t.yml:6: DATA block 1 (tabulated nk), data line 1: wavelength -1 um is not positive");
}

TEST(NkYamlErrors, BadFormulaBlocks) {
  EXPECT_EQ(parse_error("DATA:\n  - type: formula 1\n    coefficients: 0 1 0.1\n"),
            "t.yml:2: DATA block 1 (formula 1) has no wavelength_range");
  EXPECT_EQ(parse_error("DATA:\n  - type: formula 2\n    wavelength_range: 1 2\n"),
            "t.yml:2: DATA block 1 (formula 2) has no coefficients");
  EXPECT_EQ(parse_error(formula_file(1, "0.21", "0 1 0.1")),
            "t.yml:3: DATA block 1 (formula 1): wavelength_range '0.21' is not two numbers (min "
            "max, um)");
  EXPECT_EQ(parse_error(formula_file(1, "0.21 6.7 9", "0 1 0.1")),
            "t.yml:3: DATA block 1 (formula 1): wavelength_range '0.21 6.7 9' is not two numbers "
            "(min max, um)");
  EXPECT_EQ(parse_error(formula_file(1, "6.7 0.21", "0 1 0.1")),
            "t.yml:3: DATA block 1 (formula 1): wavelength_range '6.7 0.21' does not satisfy 0 < "
            "min < max");
  EXPECT_EQ(
      parse_error(formula_file(1, "0 6.7", "0 1 0.1")),
      "t.yml:3: DATA block 1 (formula 1): wavelength_range '0 6.7' does not satisfy 0 < min < max");
  EXPECT_EQ(parse_error(formula_file(1, "0.2 x", "0 1 0.1")),
            "t.yml:3: DATA block 1 (formula 1): wavelength_range: 'x' is not a number");
  EXPECT_EQ(parse_error(formula_file(1, "1 2", "0 1 zero")),
            "t.yml:4: DATA block 1 (formula 1): coefficients: 'zero' is not a number");
  EXPECT_EQ(parse_error(formula_file(1, "1 2", "\"\"")),
            "t.yml:4: DATA block 1 (formula 1): coefficients is empty");
  EXPECT_EQ(parse_error(formula_file(8, "1 2", "0.2 0.1 0.01 -0.001 0 0.5")),
            "t.yml:4: DATA block 1 (formula 8): formula 8 uses C1..C4, but C6 = 0.5 is given");
  // n = -1 everywhere: refused at the first grid point of the range screen.
  EXPECT_EQ(parse_error(formula_file(5, "1 2", "-1")),
            "t.yml:2: DATA block 1 (formula 5): n = -1 at 1 um is not a finite positive index "
            "(wavelength_range 1 2)");
}

// Malitson's formula with its range stretched over the pole at 9.896 um: n^2 < 0 below the
// pole, so the parse-time screen refuses the file instead of handing NaN to Fresnel.
TEST(NkYamlErrors, FormulaWithAPoleInsideItsRangeIsRefused) {
  const std::string err = parse_error(
      formula_file(1, "0.21 14", "0 0.6961663 0.0684043 0.4079426 0.1162414 0.8974794 9.896161"));
  EXPECT_EQ(err.rfind("t.yml:2: DATA block 1 (formula 1): n = nan at ", 0), 0u) << err;
  EXPECT_NE(err.find(" um is not a finite positive index (wavelength_range 0.21 14)"),
            std::string::npos)
      << err;
}

TEST(NkYamlErrors, ConflictingOrMissingNAndK) {
  const std::string nk_block =
      "  - type: tabulated nk\n    data: |\n        1 2 3\n        2 2 3\n";
  EXPECT_EQ(parse_error("DATA:\n" + nk_block +
                        "  - type: formula 1\n    wavelength_range: 1 2\n    coefficients: 1\n"),
            "t.yml:6: DATA block 2 (formula 1): n is already given by DATA block 1 (tabulated nk)");
  EXPECT_EQ(
      parse_error("DATA:\n" + nk_block + "  - type: tabulated k\n    data: |\n        1 0\n"),
      "t.yml:6: DATA block 2 (tabulated k): k is already given by DATA block 1 (tabulated nk)");
  EXPECT_EQ(parse_error("DATA:\n  - type: tabulated k\n    data: |\n        1 0\n"),
            "t.yml: no n data (DATA has only a tabulated k block)");
  EXPECT_EQ(parse_error("DATA:\n  - type: tabulated n\n    data: |\n        1 1.5\n        2 1.5\n"
                        "  - type: tabulated k\n    data: |\n        3 0\n        4 0\n"),
            "t.yml: n (DATA block 1, 1 to 2 um) and k (DATA block 2, 3 to 4 um) do not overlap "
            "in wavelength");
}

TEST(NkYamlErrors, BadConditions) {
  EXPECT_EQ(parse_error("CONDITIONS:\n  temperature: warm\nDATA: []\n"),
            "t.yml:2: CONDITIONS temperature 'warm' is not a number");
  EXPECT_EQ(parse_error("CONDITIONS:\n  temperature: -3\nDATA: []\n"),
            "t.yml:2: CONDITIONS temperature -3 K is not positive");
}

}  // namespace
}  // namespace brdf::io
