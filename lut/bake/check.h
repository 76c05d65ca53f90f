#pragma once
// Error of a correction table against the reference chain, measured the only way that counts:
// the fixed-point runtime's outputs minus the double-precision reference's outputs from the
// same inputs (the same float32 radiances and the same direction vectors), per band.
//
// Samples: for each material, `theta_s_samples` view zeniths (the domain's ends, the sun
// zeniths where the specular direction is inside the domain, the rest random), for each of
// them `geometries_per_theta_s` geometries (theta_i at the domain's ends and random; relative
// azimuth 0, 90 and 180 deg (in-plane backscatter, cross-plane, forward) and random; the exact
// specular direction whenever theta_s = theta_i), and `temperatures` object temperatures (the
// range's ends and random). At each sample every band is compared. rho_H at each fresh
// theta_s is the reference's own HDR integral. A band whose radiance reaches the sensor's
// saturation is flagged by both and counted, not compared.
#include <cstdint>
#include <string>
#include <vector>

#include "lut/bake/reference.h"
#include "lut/runtime/correction_table.h"
#include "lut/runtime/kernel.h"

namespace brdf::bake {

class AtmosphereTruth;  // lut/bake/atmosphere.h

struct CheckOptions {
  int theta_s_samples = 10;
  int geometries_per_theta_s = 24;
  int temperatures = 3;
  std::uint64_t seed = 1;
  rt::KernelPath path = rt::best_kernel_path();  // the kernel version measured
  // With a truth: every sample's radiance is the full-resolution at-sensor signal of that file
  // (instead of the reference chain's forward model), and TruthStats measure the recovered
  // temperature against the sample's true temperature.
  const AtmosphereTruth* truth = nullptr;
};

// Against the full-resolution truth: |T_runtime - T| (the table) and |T_reference - T| (the
// double-precision band model alone, what the table cannot do better than), in K.
struct TruthStats {
  double worst_K = 0, sum_sq_K = 0, reference_worst_K = 0, reference_sum_sq_K = 0;
  std::vector<float> errors_K;  // every compared band sample (for percentiles)
  double worst_T_K = 0;         // the sample temperature and band of the worst
  std::size_t worst_band = 0, worst_material = 0;
  long n_reference_undefined = 0;  // samples the band model cannot invert (no emission left)
  double rms_K() const;
  double reference_rms_K() const;
  double percentile_K(double p) const;  // p in [0, 100]
  void merge(const TruthStats& o);
};

struct WorstSample {
  std::size_t material = 0, band = 0;
  double theta_i_deg = 0, theta_s_deg = 0, dphi_deg = 0, T_K = 0;
  double reference = 0, runtime = 0;
};

struct ErrorStats {
  double worst_bt_K = 0, sum_sq_bt_K = 0;
  double worst_rel_radiance = 0;
  double worst_glint = 0;         // absolute error of the glint fraction
  double worst_lambertian_K = 0;  // where both define it
  long n_samples = 0;             // band samples compared
  long n_saturated = 0;           // band samples at or above saturation (flagged by both)
  long n_refused = 0;             // valid reference, runtime said "no value" (a failure)
  long n_outside_flags = 0;       // in-domain samples the runtime flagged outside (a failure)
  WorstSample worst;
  TruthStats truth;  // filled when CheckOptions::truth is set
  double rms_bt_K() const;
  void merge(const ErrorStats& o);
};

// One material (index m) of `table`.
ErrorStats measure_material(const Reference& ref, const rt::CorrectionTable& table, std::size_t m,
                            const CheckOptions& options);
// Every material.
ErrorStats measure_table(const Reference& ref, const rt::CorrectionTable& table,
                         const CheckOptions& options,
                         std::vector<ErrorStats>* per_material = nullptr);

std::string describe(const ErrorStats& e);
std::string describe(const TruthStats& t);

}  // namespace brdf::bake
