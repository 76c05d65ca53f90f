// `brdf eval` and `brdf dhr`: evaluate a model file over a geometry table.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "lut/io/csv.h"
#include "lut/io/model_toml.h"
#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "lut/physics/polarimetric.h"
#include "lut/physics/reflectance.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"
#include "tools/brdf/geometry_rows.h"

namespace brdf::cli {
namespace {

const char* kEvalHelp =
    "usage: brdf eval --model M.toml --geometry G.csv [--out OUT.csv] [--mueller]\n"
    "\n"
    "Evaluates the BRDF f_r(w_i, w_s, lambda) of a model file at every row of a geometry table.\n"
    "\n"
    "G.csv header: wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg\n"
    "  ('#' lines are comments). Output: the same columns, as given, plus brdf_per_sr (1/sr,\n"
    "  17 significant digits). Rows with theta_i or theta_s >= 90 deg get an empty brdf_per_sr\n"
    "  and are counted in one warning on stderr (exit status 0).\n"
    "\n"
    "Conventions: angles in degrees; theta from the macro-surface normal; phi_i = 0 for isotropic\n"
    "materials and in-plane forward scatter (the specular direction) at phi_s = 180 deg (phi_s = "
    "0\n"
    "is backscatter). Half/difference angles come from the unnormalized half vector w_i + w_s\n"
    "(robust at exact specular and backscatter). Index of refraction n + i kappa, kappa >= 0;\n"
    "n and kappa may instead come from nk_file = \"file.yml\" (refractiveindex.info YAML, path\n"
    "relative to the model file; wavelengths outside its range are errors, never extrapolated).\n"
    "\n"
    "M.toml: model = \"<name>\" and parameters by name; unknown keys are errors.\n"
    "\n"
    "--mueller: also the polarimetric BRDF (pBRDF, eq 85) of the same model file, as 16 columns\n"
    "  m00,m01,...,m33 (row-major Mueller matrix, 1/sr; m00 equals brdf_per_sr).\n"
    "\n"
    "Coherent part: the MBK models (mbk, mbk-polished, mbk-rough) are a specular delta\n"
    "  exp(-g_s) F(theta_i) (g_s = (4 pi sigma_s cos theta_i / lambda)^2) plus an incoherent\n"
    "  lobe. A delta has no value, so brdf_per_sr is the INCOHERENT part only (a note on stderr\n"
    "  says so once); `brdf dhr` reports the total and both parts.\n";

// The polarization conventions of --mueller (lut/physics/polarimetric.h), shared by both helps.
const char* kMuellerConventions =
    "\n"
    "Polarization conventions (--mueller):\n"
    "  Each beam's Stokes vector (s0, s1, s2, s3) is in its own (s, p) basis, s first:\n"
    "    s = (w x z)/|w x z|, perpendicular to the plane of the beam and the normal z (w = w_i\n"
    "    towards the source, w_s towards the sensor); p = k x s with k the direction of travel\n"
    "    (k = -w_i incident, k = w_s scattered), so (s, p, k) is right-handed.\n"
    "    s1 = |E_s|^2 - |E_p|^2 (> 0: s-polarized), s2 = 2 Re(E_s* E_p) (> 0: linear at +45 deg,\n"
    "    between +s and +p), s3 = 2 Im(E_s* E_p); time dependence exp(-i omega t).\n"
    "  Handedness: s3 > 0 is a field turning from +s towards +p, counterclockwise as seen from\n"
    "    the sensor looking back towards the source: right-handed about k (IEEE naming; Born &\n"
    "    Wolf call it left-handed).\n"
    "  Normal directions: theta_i = 0 takes s_i = -y (the limit along phi_i = 0); theta_s = 0\n"
    "    takes s_o = -s_i (the limit along phi_s = phi_i + 180 deg).\n"
    "  m_jk maps incident Stokes component k (irradiance) to scattered component j (radiance):\n"
    "    unpolarized light selects column 0. r_s, r_p are eqs 19-20 with p = k x s on both\n"
    "    beams (r_p = -r_s at normal incidence): a mirror at normal incidence is\n"
    "    R0 diag(1, 1, -1, -1) (+45 deg -> -45 deg, s3 -> -s3).\n";

void print_polarimetric_catalogue(std::FILE* out) {
  std::fprintf(out, "\n  Models with a polarimetric form (model in M.toml -> pBRDF):\n");
  for (const auto& m : phys::polarimetric_catalogue())
    std::fprintf(out, "    %-18s -> %s (%s): %s\n      %s\n", m.unpolarized.c_str(), m.name.c_str(),
                 m.equation.c_str(), m.summary.c_str(), m.notes.c_str());
}

// The 16 Mueller columns m00..m33 (row-major).
std::vector<std::string> mueller_column_names() {
  std::vector<std::string> names;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) names.push_back("m" + std::to_string(r) + std::to_string(c));
  return names;
}

std::unique_ptr<phys::PolarimetricBrdfModel> polarimetric_model(const phys::ModelSpec& spec,
                                                                const std::string& file) {
  try {
    return phys::make_polarimetric_model(spec);
  } catch (const phys::InputError& e) { throw phys::InputError(file + ": " + e.what()); }
}

void print_catalogue(std::FILE* out) {
  std::fprintf(out, "\nModels (name, seed equation, summary) and their parameters:\n");
  for (const auto& e : phys::model_catalogue()) {
    const auto& m = e.info;
    std::fprintf(out, "\n  %s  (%s)  %s%s%s\n", m.name.c_str(), m.equation.c_str(),
                 m.summary.c_str(), m.reciprocal ? "" : "  [not reciprocal]",
                 m.energy_conserving ? "  [energy conserving]" : "");
    for (const auto& p : m.params) {
      std::ostringstream range;
      range << (p.min_exclusive ? "(" : "[") << p.min_value << ", ";
      if (std::isinf(p.max_value))
        range << "inf)";
      else
        range << p.max_value << (p.max_exclusive ? ")" : "]");
      std::fprintf(out, "      %-12s %-6s default %-8g range %-14s %s\n", p.name.c_str(),
                   p.units.c_str(), p.default_value, range.str().c_str(), p.description.c_str());
    }
    for (const auto& o : m.options) {
      std::string choices;
      for (const auto& c : o.choices) choices += (choices.empty() ? "" : "|") + c;
      std::fprintf(out, "      %-12s = \"%s\" (default \"%s\")  %s\n", o.name.c_str(),
                   choices.c_str(), o.default_value.c_str(), o.description.c_str());
    }
    for (const auto& o : m.flags)
      std::fprintf(out, "      %-12s = true|false (default %s)  %s\n", o.name.c_str(),
                   o.default_value.c_str(), o.description.c_str());
    if (!m.notes.empty()) std::fprintf(out, "      notes: %s\n", m.notes.c_str());
  }
}

// True when the model reflects a coherent delta at some row's wavelength and incidence.
bool has_coherent_part(const phys::BrdfModel& model, const io::CsvTable& table,
                       const GeometryColumns& cols) {
  for (size_t r = 0; r < table.rows.size(); ++r) {
    const GeometryRow g = cols.read(table, r, /*need_scatter=*/false);
    if (!g.grazing &&
        model.coherent_reflectance(g.theta_i_deg * phys::kDegToRad, g.wavelength_um) > 0.0)
      return true;
  }
  return false;
}

int run_eval(int argc, char** argv) {
  Args args(argc, argv, {"model", "geometry", "out"}, {"mueller"});
  if (args.help()) {
    std::fputs(kEvalHelp, stdout);
    std::fputs(kMuellerConventions, stdout);
    print_catalogue(stdout);
    print_polarimetric_catalogue(stdout);
    return 0;
  }
  const auto spec = io::read_model_toml(args.require("model"));
  const auto model = phys::make_model(spec);
  const bool mueller = args.has("mueller");
  const auto pol = mueller ? polarimetric_model(spec, args.require("model")) : nullptr;
  const io::CsvTable table = io::read_csv(args.require("geometry"));
  const GeometryColumns cols = GeometryColumns::find(table, /*need_scatter=*/true);

  std::vector<std::string> added{"brdf_per_sr"};
  if (mueller)
    for (auto& c : mueller_column_names()) added.push_back(c);
  OutputTable out(table, added);
  size_t grazing = 0;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    const GeometryRow g = cols.read(table, r, /*need_scatter=*/true);
    if (g.grazing) {
      ++grazing;
      out.add_row(r, std::vector<std::string>(added.size(), ""));
      continue;
    }
    std::vector<std::string> values;
    try {
      const phys::ScatterGeometry sg =
          phys::scatter_geometry_deg(g.theta_i_deg, g.phi_i_deg, g.theta_s_deg, g.phi_s_deg);
      values.push_back(io::format_double(model->eval(sg, g.wavelength_um)));
      if (mueller)
        for (double m : pol->eval(sg, g.wavelength_um).m) values.push_back(io::format_double(m));
    } catch (const phys::InputError& e) {
      throw phys::InputError(table.where(r) + ": " + e.what());
    }
    out.add_row(r, values);
  }
  out.write(args.get("out"));
  if (has_coherent_part(*model, table, cols))
    std::fprintf(stderr,
                 "brdf eval: note: model '%s' also reflects a coherent specular delta exp(-g_s) F "
                 "that has no BRDF value; brdf_per_sr is its incoherent part only (brdf dhr gives "
                 "both parts)\n",
                 model->info().name.c_str());
  if (grazing > 0)
    std::fprintf(stderr,
                 "brdf eval: warning: %zu row(s) with theta_i or theta_s >= 90 deg left empty "
                 "(no surface reflection is defined there)\n",
                 grazing);
  return 0;
}

const char* kDhrHelp =
    "usage: brdf dhr --model M.toml --geometry G.csv [--out OUT.csv] [--mueller]\n"
    "\n"
    "Directional-hemispherical reflectance (eq 28): rho(w_i) = integral of f_r cos(theta_s) over\n"
    "the outgoing hemisphere, for each row's wavelength_um, theta_i_deg, phi_i_deg (theta_s_deg\n"
    "and phi_s_deg may be absent; they are ignored). Adds the columns (dimensionless)\n"
    "  dhr             the total: dhr_coherent + dhr_incoherent\n"
    "  dhr_coherent    the specular delta's share, in closed form: exp(-g_s) F(theta_i) for\n"
    "                  the MBK models (g_s = (4 pi sigma_s cos theta_i / lambda)^2), 0 otherwise\n"
    "  dhr_incoherent  the integral of the BRDF that `brdf eval` gives (eq 28)\n"
    "The emissivity a bake uses is 1 - the HDR total (eq 29, coherent share included).\n"
    "\n"
    "Accuracy: the integral is taken in half-vector space around the specular direction with an\n"
    "adaptive rule scaled to the model's lobe width, so lobes a fraction of a degree wide with\n"
    "peaks of 1e5 1/sr are resolved. Requested relative accuracy 1e-9; measured agreement with\n"
    "closed forms better than 1e-10 relative (Beckmann lobes m = 0.005..1, theta_i up to 85 deg,\n"
    "peaks to 4e5 1/sr). A row whose integral did not converge is reported in a warning.\n"
    "Rows with theta_i >= 90 deg get an empty dhr (counted in one warning).\n"
    "Same model file format and conventions as `brdf eval` (see brdf eval --help).\n"
    "\n"
    "--mueller: also the Mueller DHR of the pBRDF, rho_jk = integral of m_jk cos(theta_s) over\n"
    "  w_s (eq 28 element by element), as 16 columns m00,...,m33 (row-major, dimensionless;\n"
    "  m00 equals dhr to the integration accuracy). Row 0 is basis independent (total reflected\n"
    "  power for each incident Stokes component); rows 1-3 add scattered Stokes vectors of\n"
    "  different directions, each in its own basis. rho_00 is integrated to 1e-9 relative and\n"
    "  every other element to 1e-9 rho_00 absolute: 16 integrals per row.\n";

int run_dhr(int argc, char** argv) {
  Args args(argc, argv, {"model", "geometry", "out"}, {"mueller"});
  if (args.help()) {
    std::fputs(kDhrHelp, stdout);
    std::fputs(kMuellerConventions, stdout);
    print_polarimetric_catalogue(stdout);
    return 0;
  }
  const auto spec = io::read_model_toml(args.require("model"));
  const auto model = phys::make_model(spec);
  const bool mueller = args.has("mueller");
  const auto pol = mueller ? polarimetric_model(spec, args.require("model")) : nullptr;
  const io::CsvTable table = io::read_csv(args.require("geometry"));
  const GeometryColumns cols = GeometryColumns::find(table, /*need_scatter=*/false);
  std::vector<std::string> added{"dhr", "dhr_coherent", "dhr_incoherent"};
  if (mueller)
    for (auto& c : mueller_column_names()) added.push_back(c);
  OutputTable out(table, added);
  size_t grazing = 0, unconverged = 0;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    const GeometryRow g = cols.read(table, r, /*need_scatter=*/false);
    if (g.grazing) {
      ++grazing;
      out.add_row(r, std::vector<std::string>(added.size(), ""));
      continue;
    }
    std::vector<std::string> values;
    try {
      const double ti = g.theta_i_deg * phys::kDegToRad, pi = g.phi_i_deg * phys::kDegToRad;
      const phys::ReflectanceResult res = phys::dhr(*model, ti, pi, g.wavelength_um);
      values.push_back(io::format_double(res.value));
      values.push_back(io::format_double(res.coherent));
      values.push_back(io::format_double(res.incoherent));
      bool converged = res.converged;
      if (mueller) {
        const phys::MuellerReflectanceResult mr = phys::mueller_dhr(*pol, ti, pi, g.wavelength_um);
        for (double m : mr.value.m) values.push_back(io::format_double(m));
        converged = converged && mr.converged;
      }
      if (!converged) ++unconverged;
    } catch (const phys::InputError& e) {
      throw phys::InputError(table.where(r) + ": " + e.what());
    }
    out.add_row(r, values);
  }
  out.write(args.get("out"));
  if (grazing > 0)
    std::fprintf(stderr, "brdf dhr: warning: %zu row(s) with theta_i >= 90 deg left empty\n",
                 grazing);
  if (unconverged > 0)
    std::fprintf(stderr,
                 "brdf dhr: warning: %zu row(s) did not reach the requested accuracy within the "
                 "evaluation budget (value kept, error estimate larger than 1e-9 relative)\n",
                 unconverged);
  return 0;
}

const Registration reg_eval{{"eval", "evaluate a BRDF model over a geometry table", &run_eval}};
const Registration reg_dhr{{"dhr", "directional-hemispherical reflectance (eq 28)", &run_dhr}};

}  // namespace
}  // namespace brdf::cli
