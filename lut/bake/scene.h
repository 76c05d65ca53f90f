#pragma once
// Scene files for `brdf bake`: what one flight needs the correction tables for.
//
//   name = "three-materials"
//   [sensor]                       # bands: a uniform grid, an explicit list, or an ENVI header
//   band_first_um = 7.6            #   centre of the first band
//   band_last_um = 12.3            #   centre of the last band
//   band_count = 100
//   fwhm_um = 0.05                 #   optional (default: the band spacing)
//   # bands = [[7.6, 0.05], ...]   #   or explicit [centre_um, fwhm_um] pairs
//   # envi_header = "sensor.hdr"   #   or `wavelength` and `fwhm` of an ENVI header (um or nm)
//   saturation_K = 400            # a sample at or above L_band(saturation_K) is saturated
//   # saturation_radiance = 60    #   or the same as a radiance (W m^-2 sr^-1 um^-1)
//   # ifov_mrad = 1.8             # a pixel's full IFOV (mrad); default fov_deg / pixels
//   # pixels = 384                #   cross-track pixels (default 384, the board's frames)
//   [sun]                          # zenith range, or a UTC time window and a place (NREL SPA)
//   zenith_deg = [30, 40]          #   a number or [min, max]
//   # time_start = "2024-06-21T09:00:00Z"
//   # time_end = "2024-06-21T11:00:00Z"
//   # latitude_deg = 40.0
//   # longitude_deg = -105.0
//   # elevation_m = 1600
//   temperature_K = 5800           # solar blackbody (seed section 2.1)
//   [view]
//   fov_deg = 40                   # full cross-track field of view, centred on nadir
//   roll_max_deg = 5               # attitude limits |roll|, |pitch|
//   pitch_max_deg = 3
//   [terrain]
//   tilt_max_deg = 10              # facet tilts up to this, any azimuth (0 = flat)
//   # normal_margin_deg = 0.25     # the facet normal's uncertainty for the coherent glint
//                                  #   test (default 0.25 deg: see docs/physics.md)
//   # [site]                       # or, instead of [terrain]: a site pack (`brdf site`),
//   # file = "survey.site"         #   relative to this file; each material's domain then
//   #                              #   comes from the normals of its cells
//   #                              #   (lut/bake/site_domain.h), and a material without a
//   #                              #   cell on the site is not baked
//   [atmosphere]                   # default: the seed's blackbody shell, tau = 1, L_path = 0
//   T_atm_K = 250                  #   downwelling shell temperature
//   transmission = 1.0             #   a number or one value per band
//   path_radiance = 0.0            #   a number or one value per band (W m^-2 sr^-1 um^-1)
//   # downwelling = [...]          #   per band, instead of the shell
//   # solar_irradiance = [...]     #   per band (W m^-2 um^-1), instead of the blackbody sun
//   # file = "atm.csv"             #   or a spectral atmosphere file (docs/atmosphere.md),
//   # [[atmosphere.sun]]           #   relative to this file, optionally with solar
//   # zenith_deg = 30              #   irradiance files at several sun zeniths; a file and
//   # file = "sun30.csv"           #   inline values together are an error
//   [temperature]
//   object_K = [260, 340]          # object temperatures the budget is measured over
//   table_K = [200, 420]           # brightness-table coverage (contains object_K)
//   [budget]
//   bt_K = 0.01                    # worst-case recovered-temperature error (K)
//   relative_radiance = 1e-3       # worst-case relative error of the recovered emission
//   glint_threshold = 0.1          # glint mask: tau L_S / L_p above this
//   [[material]]                   # one or more (the material index is the order here)
//   name = "polished-aluminium"
//   model = "../materials/polished_aluminium.toml"   # model file, relative to this file
//
// Unknown keys are errors; every value is range-checked; messages are "FILE:LINE: what".
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lut/bake/site_domain.h"
#include "lut/io/atmosphere_bands.h"
#include "lut/io/atmosphere_csv.h"
#include "lut/physics/model.h"
#include "lut/physics/radiometry.h"

namespace brdf::bake {

struct SceneMaterial {
  std::string name;
  std::string model_path;  // resolved
  std::string model_text;  // the file's text (provenance)
  std::shared_ptr<const phys::BrdfModel> model;
};

struct SunSpec {
  double zenith_min_deg = 0, zenith_max_deg = 0;
  bool from_time = false;  // zenith range computed from a time window by SPA
  std::string time_start, time_end;
  double latitude_deg = 0, longitude_deg = 0, elevation_m = 0;
  double temperature_K = 5800;
};

// [[atmosphere.sun]]: a file with a solar_irradiance column for one sun zenith.
struct SceneSunNode {
  double zenith_deg = 0;
  std::string file;  // resolved
  std::shared_ptr<const io::AtmosphereSpectrum> spectrum;
};

struct Scene {
  std::string source;  // path
  std::string text;    // the scene file's text (provenance)
  std::string name;
  std::vector<phys::SpectralBand> bands;
  std::optional<double> saturation_K, saturation_radiance;
  SunSpec sun;
  double fov_deg = 0, roll_max_deg = 0, pitch_max_deg = 0;
  double tilt_max_deg = 0;  // with a site: the largest tilt of its cells (information)
  // [site]: the pack's per-material domains (null without a site). `materials` then holds
  // only the materials that lie on the site, in the scene's order.
  std::string site_file;  // resolved
  std::shared_ptr<const SiteDomain> site;
  // The coherent glint test (lut/runtime/coherent_glint.h): the pixel's full IFOV (0: from
  // fov_deg / pixels), the cross-track pixel count, the facet normal's uncertainty.
  double ifov_mrad = 0;
  std::uint32_t pixels = 384;
  double normal_margin_deg = 0.25;
  // The IFOV the tables use (rad): ifov_mrad, else fov_deg / pixels; 0 when neither is known.
  double ifov_rad() const;
  double T_atm_K = 250;
  std::vector<double> transmission, path_radiance;    // per band (filled in)
  std::vector<double> downwelling, solar_irradiance;  // per band, empty = derived
  // [atmosphere] file: the spectra (null = inline values) and what the bands took from them
  // (lut/bake/atmosphere.h fills the four per-band vectors above from them).
  std::string atmosphere_file;  // resolved
  std::string atmosphere_text;  // the file's text (provenance)
  std::shared_ptr<const io::AtmosphereSpectrum> atmosphere;
  std::vector<SceneSunNode> atmosphere_sun;          // by increasing zenith
  std::vector<io::BandAtmosphere> atmosphere_bands;  // per band
  double atmosphere_sun_zenith_deg = 0;  // where the sun table was read (mid of the range)
  double atmosphere_solar_spread = 0;    // largest relative change of a band's solar term
  double object_T_lo_K = 260, object_T_hi_K = 340;
  double table_T_lo_K = 200, table_T_hi_K = 420;
  double budget_bt_K = 0.01, budget_relative_radiance = 1e-3, glint_threshold = 0.1;
  std::vector<SceneMaterial> materials;
};

// Reads and validates a scene and loads its materials. Throws phys::InputError.
Scene read_scene(const std::string& path);
Scene parse_scene(const std::string& text, const std::string& source, const std::string& base_dir);

// ENVI header: the `wavelength` and `fwhm` lists (units from `wavelength units`: micrometers,
// nanometers). Throws phys::InputError naming the file.
std::vector<phys::SpectralBand> read_envi_bands(const std::string& path);
std::vector<phys::SpectralBand> parse_envi_bands(const std::string& text,
                                                 const std::string& source);

}  // namespace brdf::bake
