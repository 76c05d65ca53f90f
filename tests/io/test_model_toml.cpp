// Model files: strict keys, typed values, nk_file resolution and file:line messages.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <cmath>
#include <functional>

#include "lut/io/model_toml.h"
#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"
#include "lut/physics/spectral_model.h"

namespace brdf::io {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const phys::InputError& e) { return e.what(); }
  return "(no error)";
}

TEST(ModelToml, ReadsParametersAndFitStatistics) {
  const auto spec = parse_model_toml(
      "model = \"lambertian\"\nrho_d = 0.25\n[fit]\nd = 1.5\nr2 = 0.99\n", "m.toml", ".");
  EXPECT_EQ(spec.model, "lambertian");
  EXPECT_EQ(spec.params.at("rho_d"), 0.25);
}

TEST(ModelToml, IntegersAreNumbers) {
  const auto spec = parse_model_toml("model = \"lambertian\"\nrho_d = 1\n", "m.toml", ".");
  EXPECT_EQ(spec.params.at("rho_d"), 1.0);
}

TEST(ModelToml, ErrorsNameTheFile) {
  EXPECT_EQ(error_of([] { (void)parse_model_toml("rho_d = 0.2\n", "m.toml", "."); }),
            "m.toml: missing key 'model' (e.g. model = \"lambertian\")");
  EXPECT_EQ(error_of([] {
              (void)parse_model_toml("model = \"lambertian\"\nrho_q = 0.2\n", "m.toml", ".");
            }),
            "m.toml: model 'lambertian': unknown parameter 'rho_q' (allowed: rho_d)");
  EXPECT_EQ(error_of([] {
              (void)parse_model_toml("model = \"lambertian\"\nrho_d = [1, 2]\n", "m.toml", ".");
            }),
            "m.toml:2: key 'rho_d' has an unsupported type (numbers, strings, booleans and "
            "nk_file only)");
  const std::string syntax = error_of(
      [] { (void)parse_model_toml("model = \"lambertian\"\nrho_d = = 2\n", "m.toml", "."); });
  EXPECT_EQ(syntax.rfind("m.toml:2:", 0), 0u) << syntax;
  EXPECT_NE(syntax.find("TOML syntax error"), std::string::npos) << syntax;
  EXPECT_EQ(error_of([] { (void)read_model_toml("/nonexistent/m.toml"); }),
            "/nonexistent/m.toml: cannot open model file");
}

TEST(ModelToml, NkFileIsResolvedRelativeToTheModelFileAndRefusedOnNonIndexModels) {
  const auto dir = std::filesystem::temp_directory_path() / "brdf_model_toml_test";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(std::string(BRDF_DATA_DIR) + "/nk/Ni-Ordal.yml", dir / "Ni.yml",
                             std::filesystem::copy_options::overwrite_existing);
  {
    std::ofstream f(dir / "lam.toml");
    f << "model = \"lambertian\"\nnk_file = \"Ni.yml\"\n";
  }
  EXPECT_EQ(error_of([&] { (void)read_model_toml((dir / "lam.toml").string()); }),
            (dir / "lam.toml").string() +
                ": model 'lambertian': nk_file given but the model takes no refractive index");
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Spectral laws ([spectral.NAME] tables)

TEST(ModelTomlSpectral, ConstantFilesReadTheSameThroughBothReaders) {
  const std::string text =
      "model = \"lambertian\"\nrho_d = 0.25\n[fit]\nd = 1.5\nmetric = \"log\"\n";
  const auto file = parse_model_file(text, "m.toml", ".");
  EXPECT_EQ(file.spec.model, "lambertian");
  EXPECT_EQ(file.spec.params.at("rho_d"), 0.25);
  EXPECT_TRUE(file.spectral.empty());
  EXPECT_EQ(file.fit_numbers.at("d"), 1.5);
  EXPECT_EQ(file.fit_strings.at("metric"), "log");
}

// Reference: the law definitions (spectral_laws.h); a spectral file at one wavelength equals
// the constant file with the law's value there, to the last bit (same code path).
TEST(ModelTomlSpectral, PowerLawFileEvaluatesAsTheConstantModelAtEachWavelength) {
  const std::string text =
      "model = \"cook-torrance-q\"\nrho_s = 0.8\nn = 4.06\nkappa = 12.5\n"
      "[spectral.m]\nlaw = \"power\"\nvalue = 0.2\nlambda0_um = 10\nexponent = -0.5\n";
  const auto file = parse_model_file(text, "m.toml", ".");
  ASSERT_EQ(file.spectral.size(), 1u);
  const auto model = make_model(file);
  const auto g = phys::scatter_geometry_deg(30, 0, 35, 180);
  for (double w : {7.5, 10.0, 12.5}) {
    const auto plain =
        parse_model_toml("model = \"cook-torrance-q\"\nrho_s = 0.8\nn = 4.06\nkappa = 12.5\nm = " +
                             format_toml_number(0.2 * std::pow(w / 10.0, -0.5)) + "\n",
                         "p.toml", ".");
    EXPECT_EQ(model->eval(g, w), phys::make_model(plain)->eval(g, w)) << w;
  }
}

TEST(ModelTomlSpectral, TableLawInterpolatesLinearlyAndRefusesToExtrapolate) {
  const std::string text =
      "model = \"lambertian\"\n[spectral.rho_d]\nlaw = \"table\"\n"
      "wavelength_um = [8, 10, 12]\nvalue = [0.2, 0.4, 0.3]\n";
  const auto model = make_model(parse_model_file(text, "m.toml", "."));
  const auto g = phys::scatter_geometry_deg(20, 0, 40, 180);
  // f = rho_d / pi (eq 31); midway between nodes the value is the mean of the node values.
  EXPECT_NEAR(model->eval(g, 9.0), 0.3 / phys::kPi, 1e-16);
  EXPECT_NEAR(model->eval(g, 11.5), (0.25 * 0.4 + 0.75 * 0.3) / phys::kPi, 1e-16);
  EXPECT_EQ(model->eval(g, 12.0), 0.3 / phys::kPi);
  EXPECT_NE(error_of([&] { (void)model->eval(g, 12.5); }).find("outside"), std::string::npos);
  const auto hold = make_model(parse_model_file(text + "outside = \"hold\"\n", "m.toml", "."));
  EXPECT_EQ(hold->eval(g, 12.5), 0.3 / phys::kPi);
  EXPECT_EQ(hold->eval(g, 3.0), 0.2 / phys::kPi);
}

// eq 147: the Beckmann rms slope of the very rough limit is m = sqrt(2) sigma_g = 2 sigma_s/l_c,
// the same at every wavelength; eq 153: sigma_g = lambda / (pi l_c sqrt 2), proportional to lambda.
TEST(ModelTomlSpectral, SigmaGLawsFollowEqs147And153) {
  const std::string head = "model = \"cook-torrance-q\"\nrho_s = 1\nn = 4\nkappa = 10\n";
  const auto rough = parse_model_file(
      head + "[spectral.m]\nlaw = \"sigma-g-rough\"\nsigma_s_um = 4\nlc_um = 40\n", "r.toml", ".");
  ASSERT_EQ(rough.spectral.size(), 1u);
  EXPECT_NEAR(rough.spectral[0].law.at(3.39), 0.2, 1e-15);
  EXPECT_NEAR(rough.spectral[0].law.at(10.6), 0.2, 1e-15);
  const auto polished = parse_model_file(
      head + "[spectral.m]\nlaw = \"sigma-g-polished\"\nlc_um = 20\n", "p.toml", ".");
  const double m8 = polished.spectral[0].law.at(8.0);
  EXPECT_NEAR(m8, std::sqrt(2.0) * 8.0 / (phys::kPi * 20.0 * std::sqrt(2.0)), 1e-15);
  EXPECT_NEAR(polished.spectral[0].law.at(12.0) / m8, 1.5, 1e-15);
}

TEST(ModelTomlSpectral, WriterRoundTripsEveryLawExactly) {
  ModelFile f;
  f.spec.model = "cook-torrance-q";
  f.spec.params = {{"n", 4.0605}, {"kappa", 12.497}};
  phys::SpectralParameter rho{"rho_s", {}};
  rho.law.kind = phys::SpectralLawKind::kTable;
  rho.law.nodes_um = {3.39, 5.2, 10.6};
  rho.law.coefficients = {0.1, 1.0 / 3.0, 2e-5};
  rho.law.outside = phys::TableOutside::kHold;
  phys::SpectralParameter m{"m", {}};
  m.law.kind = phys::SpectralLawKind::kPower;
  m.law.coefficients = {0.123456789012345678, -0.75};
  m.law.lambda0_um = 6.0;
  f.spectral = {rho, m};
  const auto back = parse_model_file(format_model_toml(f, ""), "w.toml", ".");
  EXPECT_EQ(back.spec.params, f.spec.params);
  ASSERT_EQ(back.spectral.size(), 2u);  // in name order
  EXPECT_EQ(back.spectral[1].name, "rho_s");
  EXPECT_EQ(back.spectral[1].law.nodes_um, rho.law.nodes_um);
  EXPECT_EQ(back.spectral[1].law.coefficients, rho.law.coefficients);
  EXPECT_EQ(back.spectral[1].law.outside, phys::TableOutside::kHold);
  EXPECT_EQ(back.spectral[0].name, "m");
  EXPECT_EQ(back.spectral[0].law.coefficients, m.law.coefficients);
  EXPECT_EQ(back.spectral[0].law.lambda0_um, 6.0);
  for (auto kind : {phys::SpectralLawKind::kSigmaGRough, phys::SpectralLawKind::kSigmaGPolished}) {
    ModelFile g;
    g.spec.model = "cook-torrance-q";
    phys::SpectralParameter w{"m", {}};
    w.law.kind = kind;
    w.law.coefficients = kind == phys::SpectralLawKind::kSigmaGRough
                             ? std::vector<double>{4.29, 37.5}
                             : std::vector<double>{12.25};
    w.law.scale = std::sqrt(2.0);
    g.spectral = {w};
    const auto b = parse_model_file(format_model_toml(g, ""), "w.toml", ".");
    EXPECT_EQ(b.spectral[0].law.kind, kind);
    EXPECT_EQ(b.spectral[0].law.coefficients, w.law.coefficients);
    EXPECT_EQ(b.spectral[0].law.scale, w.law.scale);
  }
  EXPECT_EQ(format_toml_number(1.0), "1.0");
  EXPECT_EQ(format_toml_number(2e-5), "2e-05");
  EXPECT_EQ(format_toml_number(0.1), "0.1");
}

TEST(ModelTomlSpectral, StrictKeysAndConsistencyErrors) {
  const std::string head = "model = \"cook-torrance-q\"\nrho_s = 1\nn = 4\nkappa = 10\n";
  EXPECT_EQ(error_of([&] {
              (void)parse_model_file(head +
                                         "[spectral.m]\nlaw = \"power\"\nvalue = 0.2\n"
                                         "lambda0_um = 10\nexponent = 0\nslope = 2\n",
                                     "m.toml", ".");
            }),
            "m.toml:10: [spectral.m]: unknown key 'slope' for law 'power' (allowed: law, value, "
            "lambda0_um, exponent)");
  EXPECT_EQ(error_of([&] {
              (void)parse_model_file(head + "[spectral.m]\nlaw = \"cubic\"\n", "m.toml", ".");
            }),
            "m.toml: [spectral.m]: unknown spectral law 'cubic' (known: table, power, "
            "sigma-g-rough, sigma-g-polished)");
  EXPECT_EQ(error_of([&] {
              (void)parse_model_file(head +
                                         "[spectral.m]\nlaw = \"power\"\nvalue = 0.2\n"
                                         "lambda0_um = 10\n",
                                     "m.toml", ".");
            }),
            "m.toml: [spectral.m]: missing key 'exponent'");
  EXPECT_EQ(error_of([&] {
              (void)parse_model_file(head +
                                         "[spectral.rho_s]\nlaw = \"table\"\n"
                                         "wavelength_um = [8, 9]\nvalue = [1]\n",
                                     "m.toml", ".");
            }),
            "m.toml: [spectral.rho_s]: wavelength_um has 2 entries but value has 1");
  EXPECT_EQ(error_of([&] {
              (void)parse_model_file(head +
                                         "[spectral.rho_s]\nlaw = \"table\"\n"
                                         "wavelength_um = [9, 8]\nvalue = [1, 1]\n",
                                     "m.toml", ".");
            }),
            "m.toml: [spectral.rho_s]: parameter 'rho_s': law 'table': wavelength_um must be "
            "strictly increasing (9 then 8)");
  EXPECT_EQ(error_of([&] {
              (void)parse_model_file(head +
                                         "[spectral.rho_s]\nlaw = \"table\"\n"
                                         "wavelength_um = [8]\nvalue = [2]\n",
                                     "m.toml", ".");
            }),
            "m.toml: model 'cook-torrance-q': parameter 'rho_s' is given both as a constant and "
            "as a spectral law");
  EXPECT_EQ(error_of([&] {
              (void)parse_model_file(head +
                                         "[spectral.q]\nlaw = \"sigma-g-polished\"\n"
                                         "lc_um = 3\n",
                                     "m.toml", ".");
            }),
            "m.toml: [spectral.q]: missing key 'scale' (parameter = scale * sigma_g; defaults "
            "exist only for m and sigma_g)");
  // A law value outside the parameter's range is reported with the wavelength.
  const auto bad = parse_model_file(
      "model = \"lambertian\"\n[spectral.rho_d]\nlaw = \"power\"\nvalue = 0.5\n"
      "lambda0_um = 10\nexponent = 4\n",
      "m.toml", ".");
  const auto model = make_model(bad);
  EXPECT_EQ(error_of([&] { (void)model->eval(phys::scatter_geometry_deg(0, 0, 0, 180), 12.5); }),
            "model 'lambertian': parameter 'rho_d' = 1.220703125 is outside its range [0, 1] "
            "(diffuse reflectance (DHR), 1) at 12.5 um (from its spectral law)");
  // The constant-only reader refuses laws instead of dropping them.
  EXPECT_NE(error_of([&] {
              (void)parse_model_toml(
                  "model = \"lambertian\"\n[spectral.rho_d]\nlaw = \"table\"\n"
                  "wavelength_um = [8]\nvalue = [0.2]\n",
                  "m.toml", ".");
            }).find("m.toml:2: [spectral] laws are not supported here"),
            std::string::npos);
  // Foreign tables are left to the caller; without the declaration they are errors.
  const std::string spec_text = "model = \"lambertian\"\n[param.rho_d]\nstart = 0.1\n";
  EXPECT_NO_THROW((void)parse_model_file(spec_text, "s.toml", ".", {"param"}));
  EXPECT_NE(error_of([&] {
              (void)parse_model_file(spec_text, "s.toml", ".");
            }).find("key 'param' has an unsupported type"),
            std::string::npos);
}

TEST(ModelTomlSpectral, NkFileModelsEvaluateOnlyInsideTheMaterialRange) {
  const auto dir = std::filesystem::temp_directory_path() / "brdf_model_toml_spectral";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(std::string(BRDF_DATA_DIR) + "/nk/Ni-Ordal.yml", dir / "Ni.yml",
                             std::filesystem::copy_options::overwrite_existing);
  {
    std::ofstream f(dir / "ct.toml");
    f << "model = \"cook-torrance-q\"\nrho_s = 1\nnk_file = \"Ni.yml\"\n"
         "[spectral.m]\nlaw = \"sigma-g-polished\"\nlc_um = 20\n";
  }
  const auto file = read_model_file((dir / "ct.toml").string());
  EXPECT_EQ(file.nk_file, (dir / "Ni.yml").string());
  const auto model = load_model((dir / "ct.toml").string());
  const auto* spectral = dynamic_cast<const phys::SpectralModel*>(model.get());
  ASSERT_NE(spectral, nullptr);
  EXPECT_EQ(spectral->min_wavelength_um(), file.spec.index->min_wavelength_um());
  const auto g = phys::scatter_geometry_deg(30, 0, 31, 180);
  for (double w = 7.5; w <= 12.5; w += 0.5) EXPECT_GT(model->eval(g, w), 0.0) << w;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace brdf::io
