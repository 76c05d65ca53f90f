// The fit request and its runner (lut/fit/fit_request.h), the flow `brdf fit` and
// brdf_lwir.fit share: the filters in their order, the messages in the adapter's words, and the
// nk_file path rule of the fitted TOML.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>

#include "lut/fit/fit_request.h"
#include "lut/util/input_error.h"

namespace brdf::fit {
namespace {

constexpr double kRhoD = 0.1;  // the Lambertian data's reflectance: f = rho_d / pi (eq 31)

// A CSV row "wavelength, theta_i, phi_i, theta_s, phi_s, f".
std::string row(double theta_i_deg, double theta_s_deg, double phi_s_deg, double brdf_per_sr) {
  std::ostringstream s;
  s.precision(17);
  s << "10," << theta_i_deg << ",0," << theta_s_deg << "," << phi_s_deg << "," << brdf_per_sr
    << "\n";
  return s.str();
}

// Lambertian samples off specular, plus one row below the floor (a tenth of the Lambertian
// value) and one at exact specular (ten times it): the floor and the cone each drop one.
std::string lambertian_csv() {
  std::string text = "wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg,brdf_per_sr\n";
  const double f = kRhoD / std::numbers::pi;
  for (double theta_s : {0.0, 15.0, 45.0, 70.0}) text += row(20, theta_s, 0, f);
  for (double theta_s : {50.0, 70.0}) text += row(40, theta_s, 180, f);
  text += row(30, 60, 0, 0.1 * f);   // below the floor
  text += row(30, 30, 180, 10 * f);  // exact specular
  return text;
}

FitRequest lambertian_request() {
  FitRequest request;
  request.csv_text = lambertian_csv();
  request.model = "lambertian";
  request.starts = 1;
  return request;
}

// Reference: f = rho_d / pi for every kept row, so the fit gives rho_d back exactly (to the
// solver's tolerance) only when both filters dropped their row.
TEST(FitRequest, FloorAndSpecularConeDropTheirRowsBeforeTheFit) {
  FitRequest request = lambertian_request();
  request.min_brdf_per_sr = 0.5 * kRhoD / std::numbers::pi;
  request.exclude_specular_deg = 1.0;
  std::ostringstream log;
  const FitRun run = run_fit_request(request, {}, &log);
  EXPECT_EQ(run.data.rows.size(), 6u);
  EXPECT_EQ(run.result.n_points, 6u);
  ASSERT_EQ(run.result.coefficients.size(), 1u);
  EXPECT_NEAR(run.result.coefficients[0].value, kRhoD, 1e-9 * kRhoD);
  EXPECT_EQ(run.data_source, "<arrays>");
  EXPECT_NE(log.str().find("brdf fit: dropped 1 row(s) below --min-brdf-per-sr"), std::string::npos)
      << log.str();
  EXPECT_NE(log.str().find("brdf fit: dropped 1 row(s) within 1 deg of specular "
                           "(--exclude-specular-deg, the coherent spike); 6 remain"),
            std::string::npos)
      << log.str();
}

// Without a log the bad rows open the message; with one they go to the log. Either way the
// message names the adapter's option.
TEST(FitRequest, BadRowsAreRefusedInTheAdaptersWords) {
  FitRequest request = lambertian_request();
  request.csv_text += row(20, 95, 0, 0.03);  // line 10: theta_s >= 90
  FitRequestNames python_names;
  python_names.drop_bad = "drop_bad=True";
  try {
    run_fit_request(request, python_names);
    FAIL() << "bad row accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("<arrays>:10: field 'theta_s_deg' = 95", 0), 0u) << what;
    EXPECT_NE(what.find("1 bad row(s) (listed above); fix them or pass drop_bad=True"),
              std::string::npos)
        << what;
  }
  std::ostringstream log;
  try {
    run_fit_request(request, {}, &log);
    FAIL() << "bad row accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "<arrays>: 1 bad row(s) (listed above); fix them or pass --drop-bad");
    EXPECT_EQ(log.str().rfind("<arrays>:10: field 'theta_s_deg' = 95", 0), 0u) << log.str();
  }
  request.drop_bad = true;
  std::ostringstream dropped;
  EXPECT_EQ(run_fit_request(request, {}, &dropped).data.rows.size(), 8u);
  EXPECT_NE(dropped.str().find("brdf fit: dropped 1 bad row(s) (--drop-bad); 8 remain"),
            std::string::npos)
      << dropped.str();
}

TEST(FitRequest, OptionRangesAreCheckedAndNamed) {
  FitRequest request = lambertian_request();
  request.exclude_specular_deg = 90.0;
  EXPECT_THROW(
      try { run_fit_request(request); } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), "--exclude-specular-deg must be in [0, 90) deg");
        throw;
      },
      InputError);
  request.exclude_specular_deg = std::nan("");
  EXPECT_THROW(run_fit_request(request), InputError);
  request.exclude_specular_deg.reset();
  request.loss_scale = 0.0;
  EXPECT_THROW(run_fit_request(request), InputError);
  request.loss_scale = 1.0;
  request.starts = 0;
  EXPECT_THROW(run_fit_request(request), InputError);
}

// The path rule, worked by hand: relative when the two share a directory below the root.
TEST(FitRequest, NkFileIsRelativeToTheOutputWhenTheyShareATree) {
  EXPECT_EQ(nk_file_relative_to("/a/b/c/nk.yml", "/a/b/out/fit.toml"), "../c/nk.yml");
  EXPECT_EQ(nk_file_relative_to("/a/b/nk.yml", "/a/b/fit.toml"), "nk.yml");
  EXPECT_EQ(nk_file_relative_to("/data/nk.yml", "/tmp/fit.toml"), "/data/nk.yml");
  EXPECT_EQ(nk_file_relative_to("/a/./x/../nk.yml", "-"), "/a/nk.yml");
  EXPECT_EQ(nk_file_relative_to("/a/nk.yml", ""), "/a/nk.yml");
  const std::string cwd = std::filesystem::current_path().lexically_normal().string();
  EXPECT_EQ(nk_file_relative_to("nk.yml", "-"), (std::filesystem::path(cwd) / "nk.yml").string());
}

}  // namespace
}  // namespace brdf::fit
