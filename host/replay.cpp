#include "host/replay.h"

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "firmware/pipeline/calibration.h"
#include "firmware/pipeline/pixel_flags.h"
#include "host/flight_inputs.h"
#include "host/pictures.h"
#include "host/progress.h"
#include "lut/format/lut_file.h"
#include "lut/util/input_error.h"
#include "lut/runtime/kernel.h"

namespace brdf::host {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string strip_braces(std::string v) {
  while (!v.empty() && (v.front() == '{' || v.front() == ' ')) v.erase(0, 1);
  while (!v.empty() && (v.back() == '}' || v.back() == ' ')) v.pop_back();
  return v;
}

const char* extension(Interleave i) {
  switch (i) {
    case Interleave::kBsq: return ".bsq";
    case Interleave::kBil: return ".bil";
    case Interleave::kBip: return ".bip";
  }
  return ".img";
}

std::uint32_t resolve_material(const std::string& wanted, const rt::CorrectionTable& table,
                               const EnviHeader& cube, std::string& note) {
  auto names = [&] {
    std::string s;
    for (std::size_t m = 0; m < table.materials.size(); ++m)
      s += (m ? ", " : "") + std::to_string(m) + " = " + table.materials[m].name;
    return s;
  };
  auto by_name = [&](const std::string& n) -> std::optional<std::uint32_t> {
    for (std::size_t m = 0; m < table.materials.size(); ++m)
      if (table.materials[m].name == n) return static_cast<std::uint32_t>(m);
    return std::nullopt;
  };
  if (!wanted.empty()) {
    if (auto m = by_name(wanted)) {
      note = "material '" + wanted + "' (--material)";
      return *m;
    }
    char* end = nullptr;
    const long i = std::strtol(wanted.c_str(), &end, 10);
    if (end != wanted.c_str() && *end == '\0' && i >= 0 &&
        static_cast<std::size_t>(i) < table.materials.size()) {
      note = "material " + wanted + " = '" + table.materials[static_cast<std::size_t>(i)].name +
             "' (--material)";
      return static_cast<std::uint32_t>(i);
    }
    throw InputError("--material '" + wanted + "' is not in the table (" + names() + ")");
  }
  if (auto f = cube.field("lut material")) {
    const std::string n = strip_braces(*f);
    if (auto m = by_name(n)) {
      note = "material '" + n + "' (the cube header's 'lut material')";
      return *m;
    }
    throw InputError(cube.path + ": 'lut material' = '" + n + "' is not in the table (" + names() +
                     ")");
  }
  if (table.materials.size() == 1) {
    note = "material '" + table.materials[0].name + "' (the table's only material)";
    return 0;
  }
  throw InputError("the table has " + std::to_string(table.materials.size()) + " materials (" +
                   names() + "): choose one with --material or give a --materials raster");
}

struct Candidate {
  double score = -1;
  std::size_t x = 0, line = 0;
  std::uint32_t material = 0;
  std::vector<double> bt_sensor, t_brdf, t_lamb;
};

struct ThreadState {
  std::vector<double> wi, ws, normals;
  std::uint64_t masked = 0, invalid = 0, saturated = 0, outside = 0, nonphysical = 0, glint = 0;
  std::array<std::uint64_t, 32> flag_counts{};
  std::vector<std::pair<std::pair<std::size_t, std::size_t>, std::string>> invalid_where;
  double kernel_s = 0;
  Candidate max_glint, max_delta;
  std::vector<Candidate> chosen;
};

struct Maps {
  std::size_t step = 1, rows = 0, samples = 0;
  std::vector<float> temperature, glint, delta;
  std::vector<std::uint8_t> mask;
};

}  // namespace

std::size_t map_step(std::size_t lines) { return std::max<std::size_t>(1, (lines + 1199) / 1200); }

MapStyle map_orientation(const ReplayStats& st, std::size_t line_step) {
  MapStyle s;
  s.line_step = line_step;
  s.sample0_right_wing = st.sample0_right_wing;
  s.heading_deg = st.heading_deg;
  return s;
}

ReplayStats replay(const ReplayInputs& in, const ReplayOptions& opt, LineObserver* observer) {
  const auto t_start = Clock::now();
  ReplayStats st;
  // A calibration file (given, or named by the header) converts counts instead of the
  // header's gain/offset.
  CubeReader::Options cube_options;
  cube_options.external_calibration =
      !in.calibration.empty() ||
      !calibration_from_header(read_envi_header(header_path_for(in.cube))).empty();
  CubeReader cube(in.cube, cube_options);
  const EnviHeader& ch = cube.header();
  const std::size_t ns = cube.samples(), nb = cube.bands();
  const std::size_t nl = opt.max_lines ? std::min(opt.max_lines, cube.lines()) : cube.lines();
  st.lines = nl;
  st.samples = ns;
  st.bands = nb;
  st.pixels = std::uint64_t{nl} * ns;

  // The table, validated completely before use (lut/runtime).
  const rt::CorrectionTable table = rt::load_table_file(in.lut);
  if (table.bands() != nb)
    throw InputError(in.lut + ": the table has " + std::to_string(table.bands()) + " bands, " +
                     cube.data_path() + " has " + std::to_string(nb));
  for (std::size_t b = 0; b < nb; ++b)
    if (std::abs(table.center_um[b] - ch.wavelength_um[b]) > 1e-4 * table.center_um[b]) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "band %zu is centred at %.6f um in the cube, %.6f um in the table", b,
                    ch.wavelength_um[b], table.center_um[b]);
      throw InputError(ch.path + ": " + buf + " (" + in.lut + ")");
    }
  const rt::Corrector corrector(table);
  for (const auto& m : table.materials) st.material_names.push_back(m.name);

  // Materials.
  std::unique_ptr<AuxRaster> materials;
  std::uint32_t material = 0;
  if (!in.materials.empty()) {
    materials = std::make_unique<AuxRaster>(in.materials, ns, nl, "materials");
    if (materials->bands() != 1)
      throw InputError(materials->path() + ": a materials raster has 1 band, this one " +
                       std::to_string(materials->bands()));
    st.material_note = "per-pixel materials from " + materials->path();
  } else {
    material = resolve_material(in.material, table, ch, st.material_note);
  }

  // Geometry.
  std::unique_ptr<AuxRaster> geometry, normals;
  std::vector<LineNav> nav;
  if (!in.nav.empty()) nav = read_line_nav(in.nav, nl, ch, cube.data_path());
  if (!in.geometry.empty()) {
    geometry = std::make_unique<AuxRaster>(in.geometry, ns, nl, "geometry");
    if (geometry->bands() != 6)
      throw InputError(geometry->path() +
                       ": a geometry raster has 6 bands (w_i x, y, z, w_s x, "
                       "y, z), this one " +
                       std::to_string(geometry->bands()));
  } else if (nav.empty()) {
    throw InputError("no geometry: give --nav (with the sensor model options) or --geometry");
  }
  if (!in.normals.empty()) {
    if (geometry) throw InputError("--normals applies to geometry from --nav, not to --geometry");
    normals = std::make_unique<AuxRaster>(in.normals, ns, nl, "normals");
    if (normals->bands() != 2 && normals->bands() != 3)
      throw InputError(normals->path() +
                       ": a normals raster has 3 bands (east, north, up) or 2 "
                       "(slope_deg, aspect_deg), this one " +
                       std::to_string(normals->bands()));
  }
  fw::SensorModelConfig sensor = in.sensor;
  sensor.pixels = static_cast<std::uint32_t>(ns);
  double delta_t_s = in.delta_t_s;
  std::unique_ptr<NavGeometry> nav_geometry;
  const std::optional<HeaderSensorModel> declared = sensor_model_from_header(ch);
  auto describe = [](const fw::SensorModelConfig& m, double dt) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "FOV %.9g deg, boresight %.9g/%.9g/%.9g deg, %sflipped, slope %.9g aspect %.9g "
                  "deg, delta T %s",
                  m.fov_deg, m.boresight_roll_deg, m.boresight_pitch_deg, m.boresight_yaw_deg,
                  m.flip_across_track ? "" : "not ", m.slope_deg, m.aspect_deg,
                  dt < 0 ? "built in" : (std::to_string(dt) + " s").c_str());
    return std::string(buf);
  };
  if (geometry) {
    st.geometry_note = "geometry raster " + geometry->path();
  } else {
    if (declared && !in.sensor_explicit) {
      sensor = declared->sensor;
      delta_t_s = declared->delta_t_s;
      st.geometry_note = "sensor model of the cube header (" + describe(sensor, delta_t_s) + ")";
    } else {
      st.geometry_note = "sensor model of the options (" + describe(sensor, delta_t_s) + ")";
      if (declared &&
          describe(declared->sensor, declared->delta_t_s) != describe(sensor, delta_t_s))
        st.warnings.push_back(ch.path + " declares the sensor model " +
                              describe(declared->sensor, declared->delta_t_s) +
                              "; the options' differs and is used");
    }
    try {
      nav_geometry = std::make_unique<NavGeometry>(sensor, delta_t_s);
    } catch (const std::invalid_argument& e) { throw InputError(ch.path + ": " + e.what()); }
  }

  st.sample0_right_wing =
      nav_geometry ? sensor.flip_across_track : (declared && declared->sensor.flip_across_track);
  if (!nav.empty()) {
    double e = 0, n = 0;
    for (std::size_t l = 0; l < nl; ++l) {
      e += std::sin(nav[l].yaw_deg * M_PI / 180.0);
      n += std::cos(nav[l].yaw_deg * M_PI / 180.0);
    }
    if (std::hypot(e, n) > 1e-9 * static_cast<double>(nl)) {
      double h = std::atan2(e, n) * 180.0 / M_PI;
      if (h < 0) h += 360.0;
      st.heading_deg = h;
    }
  }

  // Calibration of counts: the one given, else the one the header names (the firmware copies
  // its calibration beside the products), else the header's gain/offset.
  std::unique_ptr<fw::Calibration> calibration;
  std::string cal_path = in.calibration;
  if (cal_path.empty() && cube.is_counts()) {
    cal_path = calibration_from_header(ch);
    if (!cal_path.empty())
      st.calibration_note = "calibration " + cal_path + " (the cube header's 'calibration file')";
  } else if (!cal_path.empty()) {
    st.calibration_note = "calibration " + cal_path + " (--calibration)";
  }
  if (!cal_path.empty()) {
    if (!cube.is_counts())
      throw InputError(cal_path + ": a calibration applies to counts; " + cube.data_path() +
                       " holds radiance");
    try {
      calibration = std::make_unique<fw::Calibration>(fw::Calibration::read(cal_path));
    } catch (const std::exception& e) { throw InputError(e.what()); }
    if (calibration->pixels() != ns || calibration->bands() != nb)
      throw InputError(cal_path + ": calibration for " + std::to_string(calibration->pixels()) +
                       " pixels x " + std::to_string(calibration->bands()) +
                       " bands, the cube is " + std::to_string(ns) + " x " + std::to_string(nb));
  }

  // Products.
  std::filesystem::create_directories(opt.out_dir);
  const std::string base = (std::filesystem::path(opt.out_dir) / opt.prefix).string() + "_";
  std::vector<std::pair<std::string, std::string>> extra = {
      {"source cube", "{" + cube.data_path() + "}"},
      {"lut file", "{" + in.lut + "}"},
      {"replay material", "{" + st.material_note + "}"},
  };
  if (nav_geometry) {
    char v[160];
    std::snprintf(v, sizeof v, "%.17g", sensor.fov_deg);
    extra.emplace_back("sensor fov deg", v);
    std::snprintf(v, sizeof v, "{%.17g, %.17g, %.17g}", sensor.boresight_roll_deg,
                  sensor.boresight_pitch_deg, sensor.boresight_yaw_deg);
    extra.emplace_back("sensor boresight roll pitch yaw deg", v);
    extra.emplace_back("sensor flip across track", sensor.flip_across_track ? "1" : "0");
    std::snprintf(v, sizeof v, "{%.17g, %.17g}", sensor.slope_deg, sensor.aspect_deg);
    extra.emplace_back("terrain slope aspect deg", v);
    std::snprintf(v, sizeof v, "%.17g", delta_t_s);
    extra.emplace_back("ephemeris delta t s", v);
  }
  for (const char* key : {"frame sequence", "line time utc", "time quality"})
    if (auto v = ch.field(key); v && nl == cube.lines()) extra.emplace_back(key, *v);
  struct ProductDef {
    const char* name;
    const char* description;
    const char* units;
    EnviDataType type;
    bool spectral;
  };
  const ProductDef defs[] = {
      {"emission", "surface-leaving emission", "W m-2 sr-1 um-1", EnviDataType::kF32, true},
      {"temperature", "surface temperature per band", "K", EnviDataType::kF32, true},
      {"glint", "solar glint fraction per band", "1", EnviDataType::kF32, true},
      {"lambertian_delta", "temperature of the Lambertian treatment minus BRDF-corrected", "K",
       EnviDataType::kF32, true},
      {"glint_mask", "glint mask (1 = glint above the table threshold)", "1", EnviDataType::kU8,
       false},
      {"flags", "pixel flags (docs/per-pixel-inputs.md: kernel, board and per-line bits)", "bits",
       EnviDataType::kU32, false},
  };
  std::vector<std::unique_ptr<RasterWriter>> writers;
  for (int copy = 0; copy < (opt.geotiff_too ? 2 : 1); ++copy) {
    const RasterFormat fmt = copy == 0 ? opt.format : RasterFormat::kGeoTiff;
    if (copy == 1 && opt.format == RasterFormat::kGeoTiff) break;
    for (const ProductDef& d : defs) {
      RasterSpec s;
      s.format = fmt;
      s.interleave = opt.interleave;
      s.path = base + d.name + (fmt == RasterFormat::kGeoTiff ? ".tif" : extension(opt.interleave));
      s.samples = ns;
      s.lines = nl;
      s.bands = d.spectral ? nb : 1;
      s.type = d.type;
      s.description = std::string(d.description) + " (brdf replay)";
      s.units = d.units;
      if (d.spectral) {
        s.wavelength_um = table.center_um;
        s.fwhm_um = table.fwhm_um;
        for (std::size_t b = 0; b < nb; ++b) {
          char n[64];
          std::snprintf(n, sizeof n, "%s %.4f um", d.name, table.center_um[b]);
          s.band_names.push_back(n);
        }
      } else {
        s.band_names = {d.name};
      }
      s.extra = extra;
      s.extra.emplace_back("product units", std::string("{") + d.units + "}");
      writers.push_back(std::make_unique<RasterWriter>(std::move(s)));
      st.products.push_back(writers.back()->spec().path);
    }
  }

  // Maps kept for pictures: every step-th line.
  Maps maps;
  maps.samples = ns;
  maps.step = map_step(nl);
  maps.rows = (nl + maps.step - 1) / maps.step;
  if (opt.pictures) {
    maps.temperature.assign(maps.rows * ns, NAN);
    maps.glint.assign(maps.rows * ns, NAN);
    maps.delta.assign(maps.rows * ns, NAN);
    maps.mask.assign(maps.rows * ns, 0);
  }

  unsigned threads = opt.threads ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(
      std::min<std::size_t>(threads, std::max<std::size_t>(1, opt.block_lines)));
  st.threads = threads;
  if (observer) observer->start(threads, table);
  std::vector<ThreadState> ts(threads);
  for (auto& t : ts) {
    t.wi.resize(3 * ns);
    t.ws.resize(3 * ns);
    t.normals.resize(3 * ns);
    for (const auto& p : opt.spectrum_pixels) {
      Candidate c;
      c.x = p.first;
      c.line = p.second;
      c.score = -2;  // not seen yet
      t.chosen.push_back(c);
    }
  }

  const std::size_t block = std::max<std::size_t>(1, opt.block_lines);
  std::vector<float> rad(block * ns * nb), emission(rad.size()), temperature(rad.size()),
      glint(rad.size()), delta(rad.size());
  std::vector<std::uint32_t> flags(block * ns);
  std::vector<std::uint16_t> counts;
  std::vector<std::uint8_t> gmask(block * ns);
  std::vector<std::uint32_t> mat(block * ns, material);
  std::vector<double> geo, nrm, matraw;
  std::vector<float> cal_line;
  if (calibration) {
    counts.resize(block * ns * nb);
    cal_line.resize(ns * nb);
  }

  Progress progress(opt.label, nl, static_cast<double>(ns * nb),
                    opt.progress && stderr_is_terminal());
  for (std::size_t first = 0; first < nl; first += block) {
    const std::size_t count = std::min(block, nl - first);
    const auto t_read = Clock::now();
    std::fill(flags.begin(), flags.end(), 0u);
    std::span<float> rad_block(rad.data(), count * ns * nb);
    if (calibration) {
      cube.read_counts_bil(first, count, std::span<std::uint16_t>(counts.data(), count * ns * nb));
      fw::CalibrationStats cs;
      for (std::size_t l = 0; l < count; ++l) {
        calibration->apply(counts.data() + l * ns * nb, cal_line.data(), flags.data() + l * ns, cs);
        for (std::size_t b = 0; b < nb; ++b)
          for (std::size_t x = 0; x < ns; ++x)
            rad_block[(l * ns + x) * nb + b] = cal_line[b * ns + x];
      }
      st.saturated_samples += cs.saturated_samples;
    } else {
      st.saturated_samples += cube.read_lines(first, count, rad_block);
    }
    if (geometry) geometry->read_lines(first, count, geo);
    if (normals) normals->read_lines(first, count, nrm);
    if (materials) {
      materials->read_lines(first, count, matraw);
      for (std::size_t i = 0; i < count * ns; ++i) {
        const double v = matraw[i];
        mat[i] = (v >= 0 && v < 65536 && v == std::floor(v)) ? static_cast<std::uint32_t>(v)
                                                             : 0xFFFFFFFFu;
      }
    }
    st.seconds_read += seconds_since(t_read);

    std::atomic<std::size_t> next{0};
    auto work = [&](unsigned tid) {
      ThreadState& t = ts[tid];
      for (std::size_t l; (l = next.fetch_add(1)) < count;) {
        const std::size_t line = first + l;
        // Geometry of the line.
        if (geometry) {
          for (std::size_t x = 0; x < ns; ++x)
            for (int k = 0; k < 3; ++k) {
              t.wi[3 * x + static_cast<std::size_t>(k)] =
                  geo[(l * ns + x) * 6 + static_cast<std::size_t>(k)];
              t.ws[3 * x + static_cast<std::size_t>(k)] =
                  geo[(l * ns + x) * 6 + 3 + static_cast<std::size_t>(k)];
            }
        } else {
          const double* n_enu = nullptr;
          if (normals) {
            for (std::size_t x = 0; x < ns; ++x) {
              const double* v = &nrm[(l * ns + x) * normals->bands()];
              if (normals->bands() == 3) {
                for (int k = 0; k < 3; ++k) t.normals[3 * x + static_cast<std::size_t>(k)] = v[k];
              } else {
                // gdaldem slope/aspect: the facet faces the downslope azimuth A.
                const double s = v[0] * M_PI / 180.0, a = v[1] * M_PI / 180.0;
                const bool flat = !(v[1] >= 0);  // gdaldem writes -9999 aspect on flat ground
                t.normals[3 * x] = flat ? 0.0 : std::sin(s) * std::sin(a);
                t.normals[3 * x + 1] = flat ? 0.0 : std::sin(s) * std::cos(a);
                t.normals[3 * x + 2] = flat ? 1.0 : std::cos(s);
              }
            }
            n_enu = t.normals.data();
          }
          nav_geometry->line(nav[line], n_enu, t.wi.data(), t.ws.data());
        }
        std::uint32_t line_flags = 0;
        if (!nav.empty()) {
          if (nav[line].nav_stale) line_flags |= fw::kFwNavStale;
          if (!nav[line].time_locked) line_flags |= fw::kFwTimeNotLocked;
        }
        const auto t_k = Clock::now();
        for (std::size_t x = 0; x < ns; ++x) {
          const std::size_t p = l * ns + x, o = p * nb;
          const rt::PixelGeometry g = rt::prepare_geometry(&t.wi[3 * x], &t.ws[3 * x]);
          const rt::PixelOutputs outs{
              std::span<float>(&emission[o], nb), std::span<float>(&temperature[o], nb),
              std::span<float>(&glint[o], nb), std::span<float>(&delta[o], nb)};
          const std::uint32_t f =
              corrector.correct_pixel(std::span<const float>(&rad[o], nb), g, mat[p], outs);
          flags[p] |= f | line_flags;
        }
        t.kernel_s += seconds_since(t_k);
        // Input flags, counts and maps.
        for (std::size_t x = 0; x < ns; ++x) {
          const std::size_t p = l * ns + x, o = p * nb;
          std::uint32_t& fl = flags[p];
          for (std::size_t b = 0; b < nb; ++b) {
            if (rad[o + b] == FLT_MAX)
              fl |= fw::kFwSaturatedCounts;
            else if (std::isnan(rad[o + b]))
              fl |= fw::kFwBadPixel;
          }
          gmask[p] = (fl & rt::kFlagGlint) ? 1 : 0;
          const bool is_masked =
              (fl & (fw::kMaskingFlags | fw::kFwSaturatedCounts | fw::kFwBadPixel)) != 0;
          t.masked += is_masked;
          t.invalid += (fl & rt::kFlagInvalidInput) != 0;
          t.saturated += (fl & (std::uint32_t{rt::kFlagSaturated} | fw::kFwSaturatedCounts)) != 0;
          t.outside += (fl & rt::kFlagOutsideDomain) != 0;
          t.nonphysical += (fl & rt::kFlagNonPhysical) != 0;
          t.glint += gmask[p];
          for (int k = 0; k < 32; ++k) t.flag_counts[static_cast<std::size_t>(k)] += (fl >> k) & 1u;
          if ((fl & rt::kFlagInvalidInput) && t.invalid_where.size() < 8) {
            std::string why = "material index " + std::to_string(mat[p]) + " unknown";
            for (std::size_t b = 0; b < nb; ++b)
              if (!(rad[o + b] >= 0) || !std::isfinite(rad[o + b])) {
                char buf[96];
                std::snprintf(buf, sizeof buf, "band %zu radiance %g", b,
                              static_cast<double>(rad[o + b]));
                why = buf;
                break;
              }
            t.invalid_where.push_back({{line, x}, why});
          }
          double tsum = 0, dsum = 0, gmax = -1;
          int tn = 0, dn = 0;
          for (std::size_t b = 0; b < nb; ++b) {
            if (std::isfinite(temperature[o + b])) {
              tsum += static_cast<double>(temperature[o + b]);
              ++tn;
            }
            if (std::isfinite(delta[o + b])) {
              dsum += static_cast<double>(delta[o + b]);
              ++dn;
            }
            if (std::isfinite(glint[o + b]))
              gmax = std::max(gmax, static_cast<double>(glint[o + b]));
          }
          if (opt.pictures && line % maps.step == 0) {
            // A Lambertian treatment outside the table voids only the difference map (its
            // values are NaN there); T_o and the glint fraction of the pixel are good.
            const bool map_masked =
                (fl & ((fw::kMaskingFlags & ~std::uint32_t{rt::kFlagLambertianRange}) |
                       fw::kFwSaturatedCounts | fw::kFwBadPixel)) != 0;
            const std::size_t r = (line / maps.step) * ns + x;
            maps.temperature[r] = tn && !map_masked ? static_cast<float>(tsum / tn) : NAN;
            maps.delta[r] = dn && !map_masked ? static_cast<float>(dsum / dn) : NAN;
            maps.glint[r] = gmax >= 0 && !map_masked ? static_cast<float>(gmax) : NAN;
            maps.mask[r] = map_masked;
          }
          // Spectrum candidates.
          auto capture = [&](Candidate& c, double score) {
            c.score = score;
            c.x = x;
            c.line = line;
            c.material = mat[p];
            c.bt_sensor.assign(nb, NAN);
            c.t_brdf.assign(nb, NAN);
            c.t_lamb.assign(nb, NAN);
            for (std::size_t b = 0; b < nb; ++b) {
              c.bt_sensor[b] =
                  corrector.brightness_temperature(static_cast<std::uint32_t>(b), rad[o + b]);
              c.t_brdf[b] = temperature[o + b];
              c.t_lamb[b] =
                  static_cast<double>(temperature[o + b]) + static_cast<double>(delta[o + b]);
            }
          };
          if (!is_masked && tn == static_cast<int>(nb)) {
            if (gmax > t.max_glint.score) capture(t.max_glint, gmax);
            const double ad = dn ? std::abs(dsum / dn) : -1;
            if (ad > t.max_delta.score && mat[p] != t.max_glint.material) capture(t.max_delta, ad);
          }
          for (Candidate& c : t.chosen)
            if (c.x == x && c.line == line) capture(c, 0);
        }
        if (observer) {
          LineView v;
          v.line = line;
          v.samples = ns;
          v.bands = nb;
          v.radiance = &rad[l * ns * nb];
          v.wi = t.wi.data();
          v.ws = t.ws.data();
          v.material = &mat[l * ns];
          v.emission = &emission[l * ns * nb];
          v.temperature = &temperature[l * ns * nb];
          v.glint = &glint[l * ns * nb];
          v.lambertian_delta = &delta[l * ns * nb];
          v.flags = &flags[l * ns];
          observer->on_line(v, tid);
        }
        progress.advance(1);
      }
    };
    if (threads == 1) {
      work(0);
    } else {
      std::vector<std::thread> pool;
      for (unsigned t = 0; t < threads; ++t) pool.emplace_back(work, t);
      for (auto& th : pool) th.join();
    }

    const auto t_write = Clock::now();
    const std::size_t n = count * ns * nb;
    const std::size_t per_copy = std::size(defs);
    for (std::size_t w = 0; w < writers.size(); ++w) {
      RasterWriter& wr = *writers[w];
      switch (w % per_copy) {
        case 0: wr.write_lines(first, count, std::span<const float>(emission.data(), n)); break;
        case 1: wr.write_lines(first, count, std::span<const float>(temperature.data(), n)); break;
        case 2: wr.write_lines(first, count, std::span<const float>(glint.data(), n)); break;
        case 3: wr.write_lines(first, count, std::span<const float>(delta.data(), n)); break;
        case 4:
          wr.write_lines(first, count, std::span<const std::uint8_t>(gmask.data(), count * ns));
          break;
        case 5:
          wr.write_lines(first, count, std::span<const std::uint32_t>(flags.data(), count * ns));
          break;
      }
    }
    st.seconds_write += seconds_since(t_write);
  }
  progress.finish();
  for (auto& w : writers) w->close();

  // Merge the workers' counts.
  std::vector<std::pair<std::pair<std::size_t, std::size_t>, std::string>> invalid_where;
  Candidate max_glint, max_delta;
  std::vector<Candidate> chosen(opt.spectrum_pixels.size());
  for (const ThreadState& t : ts) {
    st.masked_pixels += t.masked;
    st.invalid_input_pixels += t.invalid;
    st.saturated_pixels += t.saturated;
    st.outside_domain_pixels += t.outside;
    st.nonphysical_pixels += t.nonphysical;
    st.glint_pixels += t.glint;
    for (std::size_t k = 0; k < 32; ++k) st.flag_counts[k] += t.flag_counts[k];
    st.seconds_kernel += t.kernel_s;
    invalid_where.insert(invalid_where.end(), t.invalid_where.begin(), t.invalid_where.end());
    if (t.max_glint.score > max_glint.score) max_glint = t.max_glint;
    for (std::size_t i = 0; i < chosen.size(); ++i)
      if (t.chosen[i].score > chosen[i].score) chosen[i] = t.chosen[i];
  }
  for (const ThreadState& t : ts)
    if (t.max_delta.score > max_delta.score && t.max_delta.material != max_glint.material)
      max_delta = t.max_delta;
  std::sort(invalid_where.begin(), invalid_where.end());
  for (std::size_t i = 0; i < invalid_where.size() && i < 5; ++i)
    st.first_invalid.push_back("line " + std::to_string(invalid_where[i].first.first) + " sample " +
                               std::to_string(invalid_where[i].first.second) + ": " +
                               invalid_where[i].second);

  // Pictures.
  if (opt.pictures) {
    const MapStyle oriented = map_orientation(st, maps.step);
    MapStyle s = oriented;
    s.title = "Surface temperature T_o (band mean), BRDF-corrected";
    s.units = "K";
    st.pictures.push_back(base + "temperature.png");
    write_map_png(st.pictures.back(), maps.temperature, maps.rows, ns, s, &maps.mask);
    s = oriented;
    s.title = "Solar glint fraction tau L_S / L_p (band maximum)";
    s.units = "1 (fraction)";
    s.scale = ColorScale::kMagma;
    s.lo = 0.0;
    st.pictures.push_back(base + "glint.png");
    write_map_png(st.pictures.back(), maps.glint, maps.rows, ns, s, &maps.mask);
    s = oriented;
    s.title = "Lambertian minus BRDF-corrected temperature (band mean)";
    s.units = "K";
    s.scale = ColorScale::kDiverging;
    st.pictures.push_back(base + "lambertian_delta.png");
    write_map_png(st.pictures.back(), maps.delta, maps.rows, ns, s, &maps.mask);

    std::vector<Candidate> spectra;
    if (!opt.spectrum_pixels.empty()) {
      for (std::size_t i = 0; i < chosen.size(); ++i) {
        if (chosen[i].score < -1)
          st.warnings.push_back("spectrum pixel (" + std::to_string(opt.spectrum_pixels[i].first) +
                                ", " + std::to_string(opt.spectrum_pixels[i].second) +
                                ") is outside the replayed lines");
        else
          spectra.push_back(chosen[i]);
      }
    } else {
      if (max_glint.score >= 0) spectra.push_back(max_glint);
      if (max_delta.score >= 0) spectra.push_back(max_delta);
    }
    for (const Candidate& c : spectra) {
      SpectrumPlot plot;
      const std::string mname =
          c.material < table.materials.size() ? table.materials[c.material].name : "?";
      char title[200];
      std::snprintf(title, sizeof title, "Pixel (sample %zu, line %zu), %s", c.x, c.line,
                    mname.c_str());
      plot.title = title;
      plot.y_label = "temperature (K)";
      plot.wavelength_um = table.center_um;
      plot.series.push_back({"at-sensor brightness T", c.bt_sensor, 2, 5});
      plot.series.push_back({"T_o, BRDF-corrected", c.t_brdf, 0, 0});
      plot.series.push_back({"T_o, Lambertian assumption", c.t_lamb, 1, 1});
      const std::string path =
          base + "spectrum_s" + std::to_string(c.x) + "_l" + std::to_string(c.line) + ".png";
      write_spectrum_png(path, plot);
      st.pictures.push_back(path);
      st.spectrum_pixels.push_back({c.x, c.line});
    }
  }

  st.seconds_total = seconds_since(t_start);
  const double samples = static_cast<double>(st.pixels) * static_cast<double>(nb);
  st.kernel_samples_per_s = st.seconds_kernel > 0 ? samples / st.seconds_kernel : 0;
  st.total_samples_per_s = st.seconds_total > 0 ? samples / st.seconds_total : 0;
  return st;
}

ProductComparison compare_products(const std::string& ours, const std::string& theirs) {
  ProductComparison c;
  const EnviHeader a = read_envi_header(header_path_for(ours));
  const EnviHeader b = read_envi_header(header_path_for(theirs));
  c.ours = header_path_for(ours) == ours ? data_path_for(a.path) : ours;
  c.theirs = header_path_for(theirs) == theirs ? data_path_for(b.path) : theirs;
  if (a.samples != b.samples || a.lines != b.lines || a.bands != b.bands ||
      a.data_type != b.data_type || a.interleave != b.interleave || a.byte_order != b.byte_order)
    throw InputError(c.ours + " and " + c.theirs + " differ in shape, type or interleave");
  std::ifstream fa(c.ours, std::ios::binary), fb(c.theirs, std::ios::binary);
  if (!fa || !fb) throw InputError("cannot open " + c.ours + " or " + c.theirs);
  fa.seekg(static_cast<std::streamoff>(a.header_offset));
  fb.seekg(static_cast<std::streamoff>(b.header_offset));
  const std::size_t size = a.sample_bytes();
  const std::uint64_t total = std::uint64_t{a.samples} * a.lines * a.bands;
  c.samples = total;
  std::vector<char> ba(1 << 20), bb(1 << 20);
  std::uint64_t index = 0;
  while (index < total) {
    const std::size_t n =
        static_cast<std::size_t>(std::min<std::uint64_t>(ba.size() / size, total - index));
    fa.read(ba.data(), static_cast<std::streamsize>(n * size));
    fb.read(bb.data(), static_cast<std::streamsize>(n * size));
    if (!fa || !fb) throw InputError("short read comparing " + c.ours + " and " + c.theirs);
    for (std::size_t i = 0; i < n; ++i) {
      if (std::memcmp(&ba[i * size], &bb[i * size], size) == 0) continue;
      if (c.differing++ == 0) {
        const std::uint64_t k = index + i;
        std::uint64_t line = 0, band = 0, x = 0;
        switch (a.interleave) {
          case Interleave::kBil:
            line = k / (a.samples * a.bands);
            band = (k / a.samples) % a.bands;
            x = k % a.samples;
            break;
          case Interleave::kBip:
            line = k / (a.samples * a.bands);
            x = (k / a.bands) % a.samples;
            band = k % a.bands;
            break;
          case Interleave::kBsq:
            band = k / (a.samples * a.lines);
            line = (k / a.samples) % a.lines;
            x = k % a.samples;
            break;
        }
        std::ostringstream os;
        os << "line " << line << " band " << band << " sample " << x;
        if (a.data_type == EnviDataType::kF32) {
          float va, vb;
          std::memcpy(&va, &ba[i * size], 4);
          std::memcpy(&vb, &bb[i * size], 4);
          os.precision(9);
          os << ": ours " << va << ", theirs " << vb;
        }
        c.first_difference = os.str();
      }
    }
    index += n;
  }
  return c;
}

std::string format_replay_summary(const ReplayStats& s) {
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf, "replayed %zu lines x %zu samples x %zu bands (%s)\n", s.lines,
                s.samples, s.bands, s.material_note.c_str());
  o << buf;
  if (!s.geometry_note.empty()) o << "geometry: " << s.geometry_note << "\n";
  if (!s.calibration_note.empty()) o << "counts: " << s.calibration_note << "\n";
  std::snprintf(buf, sizeof buf,
                "kernel: %.1f M pixel-band samples/s per core (%u threads); end to end %.1f M "
                "samples/s, %.2f s (read %.2f s, write %.2f s)\n",
                s.kernel_samples_per_s * 1e-6, s.threads, s.total_samples_per_s * 1e-6,
                s.seconds_total, s.seconds_read, s.seconds_write);
  o << buf;
  std::snprintf(buf, sizeof buf,
                "pixels: %llu, masked %llu (invalid input %llu, saturated %llu, outside the table "
                "domain %llu, non-physical %llu), glint %llu\n",
                static_cast<unsigned long long>(s.pixels),
                static_cast<unsigned long long>(s.masked_pixels),
                static_cast<unsigned long long>(s.invalid_input_pixels),
                static_cast<unsigned long long>(s.saturated_pixels),
                static_cast<unsigned long long>(s.outside_domain_pixels),
                static_cast<unsigned long long>(s.nonphysical_pixels),
                static_cast<unsigned long long>(s.glint_pixels));
  o << buf;
  for (const auto& w : s.first_invalid) o << "  masked (invalid input): " << w << "\n";
  for (const auto& w : s.warnings) o << "warning: " << w << "\n";
  for (const auto& p : s.products) o << "product: " << p << "\n";
  for (const auto& p : s.pictures) o << "picture: " << p << "\n";
  return o.str();
}

}  // namespace brdf::host
