#pragma once
// Scene -> correction tables: derive the geometry domain, decide per material and band what
// the scene needs, grow each table until its share of the error budget holds (measured against
// the reference chain), and measure the whole table end to end.
//
// Budget split (fractions of the brightness-temperature budget B, per band and material, turned
// into radiance tolerances through eps dL_band/dT at the cold end of the object range):
//   brightness tables 0.10 B, emissivity table 0.15 B, solar table interpolation 0.25 B,
//   solar rank truncation 0.15 B, a dropped solar term 0.20 B; the rest (fixed-point
//   quantization, float32 arithmetic) is measured in the end-to-end check. A material whose
//   end-to-end check exceeds B (or the relative-radiance budget) is rebuilt with every share
//   halved, up to three times.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "lut/bake/check.h"
#include "lut/bake/domain.h"
#include "lut/bake/reference.h"
#include "lut/bake/scene.h"
#include "lut/format/lut_file.h"
#include "lut/runtime/correction_table.h"

namespace brdf::bake {

// "brdf X.Y.Z": the product's version (the project VERSION of the top-level CMakeLists.txt),
// written into every table's provenance.
std::string product_tool_version();

struct BakeOptions {
  std::uint32_t max_rank = 12;
  std::uint64_t max_table_nodes = 300000;  // per material solar table
  CheckOptions check;                      // the end-to-end measurement
  std::ostream* log = nullptr;             // progress lines (stderr in the tool)
  std::string tool_version = product_tool_version();
  // Overrides for experiments (bench): 0 = let the search decide.
  std::uint32_t force_bt_shift = 0;
  double share_scale = 1.0;  // multiplies every share (< 1: tighter tables)
  bool force_table = false;  // never drop or simplify a solar term
  // asinh-mapped p, q axes (nodes concentrated at the specular direction). Off by default: in
  // the log2 domain a Beckmann-like lobe is a paraboloid in the half-vector slopes (p, q),
  // which uniform cubic interpolation follows almost exactly; a mapping would bend it.
  bool asinh_axes = false;
};

struct MaterialDecision {
  std::string name;
  std::string solar, solar_why;
  std::string emissivity, emissivity_why;
  std::uint32_t n_theta_i = 0, n_p = 0, n_q = 0, rank = 0, n_theta_s = 0;
  std::uint64_t bytes = 0;
  double max_solar_effect_K = 0;  // temperature effect of the whole solar term (max over domain)
  ErrorStats error;
  int rounds = 1;
};

struct BakeResult {
  rt::CorrectionTable table;
  GeometryDomain domain;
  std::vector<MaterialDecision> materials;
  std::string bt_why;
  ErrorStats error;
  bool meets_budget = false;
  bool measured = true;  // false: the end-to-end check was not run (rebake_atmosphere, quick)
  double seconds = 0;
  std::string report;  // what was kept, dropped and why; sizes; achieved errors
};

BakeResult bake(const Scene& scene, const BakeOptions& options);
// The same with a caller's reference chain (its HDR cache is shared across bakes of one scene).
BakeResult bake(const Scene& scene, const BakeOptions& options, const Reference& reference);

// Atmosphere-only re-bake (issue 18 item 5): the table of `old_file` (baked from a scene with
// the same bands, materials and model files, geometry domain, glint threshold, table
// temperature range and budget as `scene`: otherwise phys::InputError, one line naming the
// first difference) with the scene's atmosphere, no BRDF table recomputed. Rebuilt: the
// atmosphere columns and the brightness tables (plain and, with a spectral file, the emission's
// B~_b / tau_b). Per material: the emissivity table is kept (it does not depend on the
// atmosphere); a Lambertian c_b = E_sun,b f_b is scaled by r_b = E'_b / E_b; a log2 solar table
// y = log2(L_S + F) takes r_b as an offset, log2(E' cos f + F r_b) = y + log2 r_b, with the
// floor re-derived as a full bake would (F' = 0.01 min_b tol_b): L_S then carries the bias
// F r_b - F' per band, reported in K; a dropped solar term is re-surveyed (BRDF values over the
// domain, no table) and a material whose drop decision changes is refused (bake in full).
// `check`: run the end-to-end measurement (else result.measured = false).
BakeResult rebake_atmosphere(const Scene& scene, const lut::LutFile& old_file,
                             const BakeOptions& options, bool check);

// The file: the tables plus provenance text sections PROV (key = value lines), SCENE (the
// scene file), MODEL.<m> (each material's model file) and REPORT (the bake report).
void write_lut(const BakeResult& result, const Scene& scene, const std::string& path,
               const std::string& tool_version);

// Size in bytes of the table arrays (what the runtime keeps in memory).
std::uint64_t table_bytes(const rt::CorrectionTable& t);

}  // namespace brdf::bake
