// `brdf scene`: the chapter II scene model (eqs 2-3) for a material over a geometry table.
#include <cstdio>
#include <memory>
#include <string>

#include "lut/io/csv.h"
#include "lut/io/scene_toml.h"
#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "lut/physics/reflectance.h"
#include "lut/physics/scene.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"
#include "tools/brdf/geometry_rows.h"

namespace brdf::cli {
namespace {

const char* kHelp =
    "usage: brdf scene --scene S.toml --geometry G.csv [--out OUT.csv]\n"
    "       brdf scene --table-2-1\n"
    "\n"
    "Pupil-plane radiance of one material under the seed's simple scene model (eqs 2-3):\n"
    "  L_S = Omega_sun L_B(T_sun) cos(theta_i) f_r      reflected sunlight\n"
    "  L_e = (1 - rho_H(w_s)) L_B(T_object)            self-emission (Kirchhoff, opaque)\n"
    "  L_d = rho_H(w_s) L_B(T_atm)                     downwelling from a blackbody shell\n"
    "  L_p = tau (L_S + L_e + L_d) + L_path,  T_b = brightness temperature of L_p (eq 5)\n"
    "w_i is the direction to the Sun (theta_i = solar zenith on the surface), w_s to the sensor.\n"
    "rho_H(w_s) is the material's hemispherical-directional reflectance (eq 1), integrated\n"
    "numerically (rho_d exactly for a Lambertian).\n"
    "\n"
    "G.csv: wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg (as brdf eval).\n"
    "Adds: L_sun,L_emit,L_down,L_path,L_total (W m^-2 sr^-1 um^-1, at the pupil: the surface\n"
    "terms include tau) and T_b_K (K). Rows with theta_i or theta_s >= 90 deg are left empty.\n"
    "\n"
    "S.toml keys: material = \"model.toml\" (relative to S.toml) or an inline [material] table;\n"
    "T_sun_K (5800), T_object_K (300), T_atm_K (250), transmission (1), path_radiance (0),\n"
    "sun_radius_m (6.957e8), sun_distance_m (1.495978707e11). The Sun's solid angle is the\n"
    "exact cone 2 pi (1 - cos a), sin a = R/d. Planck with SI-2019 exact h, c, k.\n"
    "\n"
    "--table-2-1 prints the seed's Table 2.1 (Lambertian, 8 um, theta_i = 45 deg).\n";

int run_scene(int argc, char** argv) {
  Args args(argc, argv, {"scene", "geometry", "out"}, {"table-2-1"});
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (args.has("table-2-1")) {
    std::fputs(phys::format_table_2_1().c_str(), stdout);
    return 0;
  }
  const io::SceneFile scene = io::read_scene_toml(args.require("scene"));
  const auto model = phys::make_model(scene.material);
  const io::CsvTable table = io::read_csv(args.require("geometry"));
  const GeometryColumns cols = GeometryColumns::find(table, true);
  OutputTable out(table, {"L_sun", "L_emit", "L_down", "L_path", "L_total", "T_b_K"});
  size_t grazing = 0;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    const GeometryRow g = cols.read(table, r, true);
    if (g.grazing) {
      ++grazing;
      out.add_row(r, {"", "", "", "", "", ""});
      continue;
    }
    try {
      const auto geom =
          phys::scatter_geometry_deg(g.theta_i_deg, g.phi_i_deg, g.theta_s_deg, g.phi_s_deg);
      const double rho_H = phys::hdr(*model, g.theta_s_deg * phys::kDegToRad,
                                     g.phi_s_deg * phys::kDegToRad, g.wavelength_um)
                               .value;
      const phys::SceneRadiance L =
          phys::scene_radiance(*model, geom, g.wavelength_um, rho_H, scene.conditions);
      out.add_row(r, {io::format_double(L.L_sun), io::format_double(L.L_emit),
                      io::format_double(L.L_down), io::format_double(L.L_path),
                      io::format_double(L.L_total), io::format_double(L.T_b_K)});
    } catch (const phys::InputError& e) {
      throw phys::InputError(table.where(r) + ": " + e.what());
    }
  }
  out.write(args.get("out"));
  if (grazing > 0)
    std::fprintf(stderr,
                 "brdf scene: warning: %zu row(s) with theta_i or theta_s >= 90 deg left empty\n",
                 grazing);
  return 0;
}

const Registration reg{
    {"scene", "pupil radiance and brightness temperature (eqs 2-3)", &run_scene}};

}  // namespace
}  // namespace brdf::cli
