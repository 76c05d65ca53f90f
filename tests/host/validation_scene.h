#pragma once
// The scene the validation and simulated-flight checks share, written and baked once per test
// binary: two bands (8.6 and 11.2 um, FWHM 0.1 um), three materials with closed-form
// emissivities where the checks need them (eps = 1 - rho_d for a Lambertian surface), an
// atmosphere with transmission 0.9 and path radiance 0.5 W m^-2 sr^-1 um^-1 in both bands
// (the seed's 250 K blackbody shell for the downwelling), budget 0.01 K / 1e-3:
//   0 "paint"        Lambertian, rho_d = 0.08
//   1 "grey"         Lambertian, rho_d = 0.40
//   2 "rough-metal"  Cook-Torrance (eq 72), Beckmann m = 0.3, n + i kappa = 5 + 10i
// The sun and view ranges cover both flights used with it: the host's synthetic flight
// (host/synthetic.h defaults) and the board's simulated flight (FakeNavConfig defaults).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include <unistd.h>

#include "firmware/drivers/nav_transports.h"
#include "firmware/geometry/solar_ephemeris.h"
#include "host/synthetic.h"
#include "lut/bake/baker.h"
#include "lut/bake/scene.h"

namespace brdf::host::testing {

inline constexpr double kSceneTau = 0.9, kScenePath = 0.5, kSceneTatm = 250.0;
inline constexpr double kSceneRhoPaint = 0.08, kSceneRhoGrey = 0.40;

inline void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// Scene text with the given material order (names of the three above) and atmosphere block.
inline std::string validation_scene_text(const std::string& materials_block,
                                         const std::string& atmosphere_block) {
  // The sun: the synthetic flight's and the simulated flight's zenith, +- 0.3 deg.
  const FlightGeometrySummary g = summarize_flight(SyntheticFlightConfig{});
  const fw::FakeNavConfig nav;
  const double z_fw =
      fw::sun_angles(nav.start_utc_s, nav.lat_deg, nav.lon_deg, nav.height_m).zenith_deg;
  const double z_lo = std::min(g.sun_zenith_deg, z_fw) - 0.3;
  const double z_hi = std::max(g.sun_zenith_deg, z_fw) + 0.3;
  char head[1024];
  std::snprintf(head, sizeof head,
                "name = \"validation-check\"\n\n[sensor]\nbands = [[8.6, 0.1], [11.2, 0.1]]\n"
                "saturation_K = 400\n\n[sun]\nzenith_deg = [%.4f, %.4f]\n\n"
                "[view]\nfov_deg = 40\nroll_max_deg = 1.6\npitch_max_deg = 1.0\n\n"
                "[terrain]\ntilt_max_deg = 0\n\n"
                "[temperature]\nobject_K = [280, 325]\ntable_K = [200, 420]\n\n"
                "[budget]\nbt_K = 0.01\nrelative_radiance = 1e-3\n\n",
                z_lo, z_hi);
  return std::string(head) + atmosphere_block + "\n" + materials_block;
}

inline std::string material_block(const std::string& name) {
  return "[[material]]\nname = \"" + name + "\"\nmodel = \"materials/" + name + ".toml\"\n\n";
}

inline std::string true_atmosphere_block() {
  return "[atmosphere]\nT_atm_K = 250\ntransmission = 0.9\npath_radiance = 0.5\n";
}

struct ValidationScene {
  // The folder is this process's own (ctest runs tests in parallel processes) and is removed
  // at exit.
  struct Folder {
    std::string path;
    ~Folder() {
      std::error_code ec;
      if (!path.empty()) std::filesystem::remove_all(path, ec);
    }
  } folder;
  std::string dir;         // the scene folder
  std::string scene_path;  // the true scene
  std::string lut_path;    // its table
  bake::Scene scene;
  bake::BakeResult bake;
};

inline bake::BakeOptions quick_bake_options() {
  bake::BakeOptions o;
  o.check = {4, 10, 2, 1};
  return o;
}

// Writes a scene file into the shared folder and bakes it into `lut_name`.
inline bake::BakeResult bake_scene_file(const std::string& scene_path, const std::string& lut_path,
                                        bake::Scene* scene_out = nullptr) {
  const bake::Scene sc = bake::read_scene(scene_path);
  const bake::BakeOptions o = quick_bake_options();
  bake::BakeResult r = bake::bake(sc, o);
  bake::write_lut(r, sc, lut_path, o.tool_version);
  if (scene_out) *scene_out = sc;
  return r;
}

inline const ValidationScene& validation_scene() {
  static const ValidationScene s = [] {
    ValidationScene v;
    v.dir = (std::filesystem::temp_directory_path() /
             ("brdf_host_validation_scene_" + std::to_string(::getpid())))
                .string();
    v.folder.path = v.dir;
    std::filesystem::remove_all(v.dir);
    std::filesystem::create_directories(v.dir + "/materials");
    write_text_file(v.dir + "/materials/paint.toml", "model = \"lambertian\"\nrho_d = 0.08\n");
    write_text_file(v.dir + "/materials/grey.toml", "model = \"lambertian\"\nrho_d = 0.4\n");
    write_text_file(v.dir + "/materials/rough-metal.toml",
                    "model = \"cook-torrance\"\nrho_s = 0.25\nrho_d = 0.0\nm = 0.3\nn = 5.0\n"
                    "kappa = 10.0\n");
    v.scene_path = v.dir + "/true.toml";
    write_text_file(v.scene_path,
                    validation_scene_text(material_block("paint") + material_block("grey") +
                                              material_block("rough-metal"),
                                          true_atmosphere_block()));
    v.lut_path = v.dir + "/true.lut";
    v.bake = bake_scene_file(v.scene_path, v.lut_path, &v.scene);
    return v;
  }();
  return s;
}

}  // namespace brdf::host::testing
