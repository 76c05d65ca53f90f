#pragma once
// Validation: the double-precision reference chain beside the fixed-point kernel, pixel by
// pixel and band by band, over a replayed cube.
//
// For every replayed pixel and band the reference (lut/bake/reference.h: the material's model
// evaluated at the band centre, HDR integral, band-integrated Planck, safeguarded-Newton band
// brightness temperature; no tables) inverts eqs 2-3 from the SAME inputs the kernel got: the
// same float32 radiance and the same double direction vectors. Error = kernel - reference:
//   temperature  T_o,kernel - T_o,ref (K), per band and overall: max |.|, RMS;
//   radiance     |L_e,kernel - L_e,ref| / |L_e,ref| (relative), max;
//   glint        |g_kernel - g_ref| (absolute), max; Lambertian difference (K), max.
// Samples the kernel flags outside the baked domain, view below the horizon, invalid or
// saturated are not compared (they are counted); a sample where the reference has a
// temperature and the kernel refuses one is a failure ("refused"), as is one where the kernel
// gives a number the reference says does not exist ("spurious").
//
// rho_H(theta_s) of the reference: the HDR integral is a few ms, so instead of one integral
// per pixel the reference integrates it exactly at Chebyshev nodes in theta_s over the table's
// theta_s range, per material and band, and evaluates the Chebyshev interpolant (Clenshaw) at
// each pixel's theta_s. Its error is measured against fresh HDR integrals at check points
// between the nodes; nodes are doubled (12 -> 24 -> 48) until that error is below
// rho_tolerance (1e-8 by default: 1e-6 K and less on every band for emissivities down to
// 0.01). The achieved value is reported as reference_rho_error.
//
// Pass: worst |dT| <= the table's declared budget_bt_K, worst relative radiance <=
// budget_relative_radiance (the LUT file's PROV section), and no refused or spurious sample.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "host/replay.h"
#include "lut/bake/reference.h"

namespace brdf::host {

// rho_H(theta_s) of the reference per material and band: a Chebyshev interpolant of exact HDR
// integrals (bake::Reference::rho_h) at n nodes over [lo, hi], n = 12, 24, 48 until the error
// measured against fresh integrals at check points (the range's ends and two points between
// nodes) is below `tolerance`.
class ReferenceRho {
 public:
  // Materials with used[m] (all when `used` is empty); work spread over `threads`.
  ReferenceRho(const bake::Reference& ref, double lo_rad, double hi_rad, std::vector<bool> used,
               double tolerance, unsigned threads);
  bool has(std::size_t m) const { return m < c_.size() && !c_[m].empty(); }
  // Built over exactly [lo_rad, hi_rad].
  bool covers(double lo_rad, double hi_rad) const { return lo_ == lo_rad && hi_ == hi_rad; }
  double operator()(std::size_t m, std::size_t b, double theta_s_rad) const;
  double measured_error() const { return error_; }
  int nodes() const { return nodes_; }
  double seconds() const { return seconds_; }

 private:
  double lo_, hi_;
  std::vector<std::vector<std::vector<double>>> c_;  // [m][b] Chebyshev coefficients
  double error_ = 0, seconds_ = 0;
  int nodes_ = 0;
};

struct ValidationOptions {
  std::string scene;  // scene file the table was baked from (default: PROV scene_file)
  std::size_t worst_pixels = 10;
  double rho_tolerance = 1e-8;
  bool error_map = true;
  // A rho_H interpolant already built for this table's theta_s range from the same scene (the
  // demo builds one for the synthetic flight and the validation): used instead of a new one
  // when it covers every material in use.
  const ReferenceRho* rho = nullptr;
};

struct BandError {
  double center_um = 0;
  double worst_K = 0;  // signed value of the largest |error|
  double sum_sq_K = 0;
  double worst_rel_radiance = 0;
  std::uint64_t n = 0;
  double rms_K() const;
};

struct WorstPixel {
  std::size_t line = 0, sample = 0, band = 0;
  std::string material;
  double theta_i_deg = 0, theta_s_deg = 0, dphi_deg = 0;
  double radiance = 0, T_reference_K = 0, T_kernel_K = 0, error_K = 0;
};

struct ValidationResult {
  std::vector<BandError> bands;
  double worst_bt_K = 0, rms_bt_K = 0, worst_rel_radiance = 0, worst_glint = 0,
         worst_lambertian_K = 0;
  std::uint64_t compared = 0;      // band samples compared
  std::uint64_t not_compared = 0;  // flagged band samples (outside, saturated, invalid)
  std::uint64_t refused = 0, spurious = 0;
  std::vector<WorstPixel> worst;
  double budget_bt_K = 0, budget_relative_radiance = 0;
  bool passed = false;
  double reference_seconds = 0;        // CPU seconds in the reference (all threads)
  double reference_samples_per_s = 0;  // per core
  double reference_setup_seconds = 0;  // the rho_H nodes
  double reference_rho_error = 0;      // measured bound of the rho_H interpolant
  int reference_rho_nodes = 0;
  std::string scene;
  std::string error_map;  // PNG path
};

// Replays the cube (host/replay.h; the products and pictures are written as by replay) with
// the reference beside the kernel. `replay_stats` receives the replay's own statistics.
ValidationResult validate(const ReplayInputs& inputs, const ReplayOptions& options,
                          const ValidationOptions& voptions, ReplayStats* replay_stats);

// The table file's declared budget (PROV section): {bt_K, relative_radiance}; InputError when
// the file carries none.
std::pair<double, double> declared_budget(const std::string& lut_path);

std::string format_validation_summary(const ValidationResult& v);

// A Markdown report: speed and error side by side, per-band errors, worst pixels, pictures.
void write_report(const std::string& path, const std::string& title, const ReplayInputs& inputs,
                  const ReplayStats& replay, const ValidationResult* validation,
                  const std::vector<std::string>& notes = {});

}  // namespace brdf::host
