#include "lut/bake/scene.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "lut/bake/atmosphere.h"
#include "lut/bake/domain.h"
#include "lut/format/errors.h"
#include "lut/io/model_toml.h"
#include "lut/physics/errors.h"
#include "lut/site/site_pack.h"

namespace brdf::bake {

using phys::InputError;

namespace {

std::string read_text(const std::string& path, const char* what) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open " + what);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// A TOML table read strictly: every key must be consumed; messages carry FILE:LINE.
class Reader {
 public:
  Reader(const toml::table& t, std::string source, std::string table_name)
      : t_(t), source_(std::move(source)), name_(std::move(table_name)) {}

  std::string at(const toml::node* n) const {
    const auto line = n ? n->source().begin.line : t_.source().begin.line;
    return source_ + (line ? ":" + std::to_string(line) : std::string()) + ": " +
           (name_.empty() ? "" : "[" + name_ + "] ");
  }
  const toml::node* get(const std::string& key) {
    used_.insert(key);
    return t_.get(key);
  }
  std::optional<double> number(const std::string& key, double lo, double hi, bool lo_open = false) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    const double v = as_number(n, key);
    check_range(n, key, v, lo, hi, lo_open);
    return v;
  }
  double number_or(const std::string& key, double fallback, double lo, double hi,
                   bool lo_open = false) {
    return number(key, lo, hi, lo_open).value_or(fallback);
  }
  std::optional<std::string> string(const std::string& key) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    if (!n->is_string()) throw InputError(at(n) + "'" + key + "' must be a string");
    return std::string(**n->as_string());
  }
  // A number (degenerate range) or [min, max].
  std::optional<std::pair<double, double>> range(const std::string& key, double lo, double hi) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    std::pair<double, double> r;
    if (n->is_array()) {
      const auto& a = *n->as_array();
      if (a.size() != 2) throw InputError(at(n) + "'" + key + "' must be a number or [min, max]");
      r = {as_number(&a[0], key), as_number(&a[1], key)};
    } else {
      r.first = r.second = as_number(n, key);
    }
    check_range(n, key, r.first, lo, hi, false);
    check_range(n, key, r.second, lo, hi, false);
    if (r.first > r.second)
      throw InputError(at(n) + "'" + key + "': min " + fmt(r.first) + " > max " + fmt(r.second));
    return r;
  }
  // A number (repeated `count` times) or a list of exactly `count` numbers.
  std::optional<std::vector<double>> per_band(const std::string& key, std::size_t count, double lo,
                                              double hi, bool lo_open = false) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    std::vector<double> out;
    if (n->is_array()) {
      for (const auto& e : *n->as_array()) out.push_back(as_number(&e, key));
      if (out.size() != count)
        throw InputError(at(n) + "'" + key + "' has " + std::to_string(out.size()) +
                         " values for " + std::to_string(count) + " bands");
    } else {
      out.assign(count, as_number(n, key));
    }
    for (const double v : out) check_range(n, key, v, lo, hi, lo_open);
    return out;
  }
  const toml::array* array(const std::string& key) {
    const toml::node* n = get(key);
    if (n == nullptr) return nullptr;
    if (!n->is_array()) throw InputError(at(n) + "'" + key + "' must be an array");
    return n->as_array();
  }
  void finish(const std::set<std::string>& subtables = {}) const {
    for (const auto& [k, n] : t_) {
      const std::string key(k.str());
      if (used_.count(key) || subtables.count(key)) continue;
      throw InputError(source_ + ":" + std::to_string(k.source().begin.line) + ": " +
                       (name_.empty() ? "" : "[" + name_ + "] ") + "unknown key '" + key + "'");
    }
  }
  double as_number(const toml::node* n, const std::string& key) const {
    if (n->is_integer()) return static_cast<double>(**n->as_integer());
    if (n->is_floating_point()) {
      const double v = **n->as_floating_point();
      if (std::isnan(v)) throw InputError(at(n) + "'" + key + "' is NaN");
      return v;
    }
    throw InputError(at(n) + "'" + key + "' must be a number");
  }

 private:
  void check_range(const toml::node* n, const std::string& key, double v, double lo, double hi,
                   bool lo_open) const {
    const bool ok = (lo_open ? v > lo : v >= lo) && v <= hi;
    if (!ok)
      throw InputError(at(n) + "'" + key + "' = " + fmt(v) + " is outside " +
                       (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + "]");
  }
  const toml::table& t_;
  std::string source_, name_;
  std::set<std::string> used_;
};

const toml::table* subtable(const toml::table& root, const std::string& key,
                            const std::string& source) {
  const toml::node* n = root.get(key);
  if (n == nullptr) return nullptr;
  if (!n->is_table())
    throw InputError(source + ":" + std::to_string(n->source().begin.line) + ": '" + key +
                     "' must be a table");
  return n->as_table();
}

// [atmosphere] file = ..., [[atmosphere.path]] (one, for now), [[atmosphere.sun]]: reads the
// files; the per-band values come from them later (apply_atmosphere, lut/bake/atmosphere.h).
template <class Resolve>
void read_atmosphere_files(Reader& r, const toml::table& atm, const std::string& source,
                           const Resolve& resolve, Scene& s) {
  auto file = r.string("file");
  const toml::node* paths = r.get("path");
  const toml::node* suns = r.get("sun");
  std::optional<std::string> path_file;
  if (paths != nullptr) {
    if (!paths->is_array_of_tables())
      throw InputError(r.at(paths) + "'path' must be [[atmosphere.path]] tables");
    const toml::array& a = *paths->as_array();
    if (a.size() > 1)
      throw InputError(r.at(paths) + std::to_string(a.size()) +
                       " [[atmosphere.path]] entries: several path zeniths need the per-pixel "
                       "path zenith of the kernel (not yet available); give one path");
    Reader p(*a[0].as_table(), source, "atmosphere.path");
    p.number("path_zenith_deg", 0, 89);
    p.number("height_m", -1000, 30000);
    path_file = p.string("file");
    if (!path_file) throw InputError(p.at(&a[0]) + "missing 'file'");
    p.finish();
  }
  if (file && path_file)
    throw InputError(r.at(nullptr) + "give 'file' or one [[atmosphere.path]], not both");
  if (path_file) file = path_file;
  if (!file) {
    if (suns != nullptr)
      throw InputError(r.at(suns) + "[[atmosphere.sun]] goes with a spectral atmosphere file");
    return;
  }
  for (const char* key :
       {"T_atm_K", "transmission", "path_radiance", "downwelling", "solar_irradiance"})
    if (atm.get(key) != nullptr)
      throw InputError(r.at(atm.get(key)) + "'" + key +
                       "' and a spectral atmosphere file together: give one or the other");
  s.atmosphere_file = resolve(*file);
  s.atmosphere_text = read_text(s.atmosphere_file, "atmosphere file");
  s.atmosphere = std::make_shared<const io::AtmosphereSpectrum>(
      io::parse_atmosphere_csv(s.atmosphere_text, s.atmosphere_file));
  if (suns == nullptr) return;
  if (!suns->is_array_of_tables())
    throw InputError(r.at(suns) + "'sun' must be [[atmosphere.sun]] tables");
  if (s.atmosphere->sun.present())
    throw InputError(r.at(suns) + s.atmosphere_file +
                     " has a solar_irradiance column: give it there or in [[atmosphere.sun]], "
                     "not both");
  for (const auto& e : *suns->as_array()) {
    Reader n(*e.as_table(), source, "atmosphere.sun");
    SceneSunNode node;
    const auto z = n.number("zenith_deg", 0, 89.9);
    const auto f = n.string("file");
    if (!z || !f) throw InputError(n.at(&e) + "each [[atmosphere.sun]] needs zenith_deg and file");
    n.finish();
    node.zenith_deg = *z;
    node.file = resolve(*f);
    node.spectrum = std::make_shared<const io::AtmosphereSpectrum>(
        io::read_atmosphere_csv(node.file, /*solar_only=*/true));
    if (!s.atmosphere_sun.empty() && !(node.zenith_deg > s.atmosphere_sun.back().zenith_deg))
      throw InputError(n.at(&e) + "[[atmosphere.sun]] zeniths must increase (" +
                       fmt(node.zenith_deg) + " after " + fmt(s.atmosphere_sun.back().zenith_deg) +
                       " deg)");
    s.atmosphere_sun.push_back(std::move(node));
  }
}

}  // namespace

std::vector<phys::SpectralBand> parse_envi_bands(const std::string& text,
                                                 const std::string& source) {
  // ENVI header: "key = value" lines, values in braces may span lines; keys case-insensitive.
  std::map<std::string, std::string> kv;
  std::size_t i = 0;
  if (text.rfind("ENVI", 0) != 0)
    throw InputError(source + ": not an ENVI header (first line is not 'ENVI')");
  while (i < text.size()) {
    std::size_t eol = text.find('\n', i);
    if (eol == std::string::npos) eol = text.size();
    std::string line = text.substr(i, eol - i);
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) {
      i = eol + 1;
      continue;
    }
    std::string key = line.substr(0, eq);
    std::string value = line.substr(eq + 1);
    auto trim = [](std::string s) {
      const auto a = s.find_first_not_of(" \t\r");
      const auto b = s.find_last_not_of(" \t\r");
      return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
    };
    key = trim(key);
    for (auto& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    value = trim(value);
    std::size_t next = eol + 1;
    if (!value.empty() && value[0] == '{' && value.find('}') == std::string::npos) {
      const std::size_t close = text.find('}', i + eq);
      if (close == std::string::npos)
        throw InputError(source + ": unterminated '{' in '" + key + "'");
      value = text.substr(text.find('{', i + eq), close - text.find('{', i + eq) + 1);
      next = text.find('\n', close);
      next = next == std::string::npos ? text.size() : next + 1;
    }
    kv[key] = value;
    i = next;
  }
  auto list = [&](const std::string& key) {
    std::vector<double> out;
    auto it = kv.find(key);
    if (it == kv.end()) return out;
    std::string v = it->second;
    if (v.size() < 2 || v.front() != '{' || v.back() != '}')
      throw InputError(source + ": '" + key + "' is not a {...} list");
    std::stringstream ss(v.substr(1, v.size() - 2));
    std::string item;
    while (std::getline(ss, item, ',')) {
      char* end = nullptr;
      const double x = std::strtod(item.c_str(), &end);
      while (end && (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n')) ++end;
      if (end == item.c_str() || (end && *end != '\0') || !std::isfinite(x))
        throw InputError(source + ": '" + key + "' has a non-number entry '" + item + "'");
      out.push_back(x);
    }
    return out;
  };
  const auto wl = list("wavelength");
  auto fw = list("fwhm");
  if (wl.empty()) throw InputError(source + ": no 'wavelength' list");
  if (fw.empty())
    throw InputError(source + ": no 'fwhm' list (band widths are needed for band radiances)");
  if (fw.size() != wl.size())
    throw InputError(source + ": " + std::to_string(wl.size()) + " wavelengths but " +
                     std::to_string(fw.size()) + " fwhm values");
  double scale = 1.0;
  if (auto it = kv.find("wavelength units"); it != kv.end()) {
    std::string u = it->second;
    for (auto& c : u) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (u == "nanometers" || u == "nm")
      scale = 1e-3;
    else if (u == "micrometers" || u == "microns" || u == "um")
      scale = 1.0;
    else
      throw InputError(source + ": unsupported wavelength units '" + it->second + "'");
  }
  std::vector<phys::SpectralBand> bands;
  for (std::size_t b = 0; b < wl.size(); ++b) bands.push_back({wl[b] * scale, fw[b] * scale});
  return bands;
}

std::vector<phys::SpectralBand> read_envi_bands(const std::string& path) {
  return parse_envi_bands(read_text(path, "ENVI header"), path);
}

double Scene::ifov_rad() const {
  if (ifov_mrad > 0) return ifov_mrad * 1e-3;
  return fov_deg * (3.14159265358979323846 / 180.0) / static_cast<double>(pixels);
}

Scene read_scene(const std::string& path) {
  const std::string text = read_text(path, "scene file");
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  return parse_scene(text, path, dir);
}

namespace {

// Paths in a scene are relative to the scene file's directory.
class PathResolver {
 public:
  explicit PathResolver(std::string base_dir) : base_dir_(std::move(base_dir)) {}
  std::string operator()(const std::string& p) const {
    const std::filesystem::path fp(p);
    return fp.is_absolute() ? p
                            : (std::filesystem::path(base_dir_) / fp).lexically_normal().string();
  }

 private:
  std::string base_dir_;
};

toml::table parse_toml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(source + ":" + std::to_string(e.source().begin.line) + ": " +
                     std::string(e.description()));
  }
}

// band_first_um / band_last_um / band_count [/ fwhm_um]: a uniform grid of centres.
void read_uniform_bands(Reader& r, double first, double last, double count,
                        std::optional<double> fwhm, Scene& s) {
  const int n = static_cast<int>(count);
  if (n != count) throw InputError(r.at(nullptr) + "band_count must be an integer");
  if (n > 1 && !(last > first))
    throw InputError(r.at(nullptr) + "band_last_um must exceed band_first_um");
  const double step = n > 1 ? (last - first) / (n - 1) : 0.0;
  const double w = fwhm.value_or(step);
  if (!(w > 0)) throw InputError(r.at(nullptr) + "fwhm_um is needed for a single band");
  for (int b = 0; b < n; ++b) s.bands.push_back({first + step * b, w});
}

// bands = [[centre_um, fwhm_um], ...].
void read_band_list(Reader& r, const toml::array& list, Scene& s) {
  for (const auto& e : list) {
    const toml::array* pair = e.as_array();
    if (pair == nullptr || pair->size() != 2)
      throw InputError(r.at(&e) + "each band is [centre_um, fwhm_um]");
    s.bands.push_back({r.as_number(&(*pair)[0], "bands"), r.as_number(&(*pair)[1], "bands")});
  }
}

void check_bands(Reader& r, const Scene& s) {
  if (s.bands.empty() || s.bands.size() > 1024)
    throw InputError(r.at(nullptr) + std::to_string(s.bands.size()) + " bands (1..1024 supported)");
  for (const auto& b : s.bands) {
    try {
      phys::band_response(b, b.center_um);
    } catch (const InputError& e) {
      throw InputError(r.at(nullptr) + "band " + fmt(b.center_um) + " um: " + e.what());
    }
  }
}

// [sensor]: the bands (one of three ways) and the saturation level.
void read_sensor(const toml::table& root, const std::string& source, const PathResolver& resolve,
                 Scene& s) {
  const toml::table* sensor = subtable(root, "sensor", source);
  if (sensor == nullptr) throw InputError(source + ": missing [sensor] table");
  Reader r(*sensor, source, "sensor");
  const auto first = r.number("band_first_um", 0, 1000, true);
  const auto last = r.number("band_last_um", 0, 1000, true);
  const auto count = r.number("band_count", 1, 1024);
  const auto fwhm = r.number("fwhm_um", 0, 100);
  const toml::array* list = r.array("bands");
  const auto envi = r.string("envi_header");
  const int ways = (first || last || count ? 1 : 0) + (list ? 1 : 0) + (envi ? 1 : 0);
  if (ways != 1)
    throw InputError(r.at(nullptr) +
                     "give the bands one way: band_first_um/band_last_um/band_count, "
                     "bands = [[centre, fwhm], ...], or envi_header");
  if (first || last || count) {
    if (!first || !last || !count)
      throw InputError(r.at(nullptr) + "band_first_um, band_last_um and band_count go together");
    read_uniform_bands(r, *first, *last, *count, fwhm, s);
  } else if (list) {
    if (fwhm)
      throw InputError(r.at(nullptr) +
                       "fwhm_um goes with band_first_um/band_last_um, not with bands");
    read_band_list(r, *list, s);
  } else {
    if (fwhm) throw InputError(r.at(nullptr) + "fwhm_um comes from the ENVI header");
    s.bands = read_envi_bands(resolve(*envi));
  }
  check_bands(r, s);
  s.saturation_K = r.number("saturation_K", 0, 5000, true);
  s.saturation_radiance = r.number("saturation_radiance", 0, 1e9, true);
  if (s.saturation_K && s.saturation_radiance)
    throw InputError(r.at(nullptr) + "give saturation_K or saturation_radiance, not both");
  if (!s.saturation_K && !s.saturation_radiance) s.saturation_K = 400.0;
  s.ifov_mrad = r.number_or("ifov_mrad", 0, 0, 100, true);
  s.pixels = static_cast<std::uint32_t>(r.number_or("pixels", 384, 1, 1e6));
  r.finish();
}

// [sun]: a zenith range, or a UTC time window and a place (the range then comes from SPA).
void read_sun(const toml::table& root, const std::string& source, Scene& s) {
  const toml::table* sun = subtable(root, "sun", source);
  if (sun == nullptr) throw InputError(source + ": missing [sun] table");
  Reader r(*sun, source, "sun");
  const auto z = r.range("zenith_deg", 0, 90);
  const auto t0 = r.string("time_start");
  const auto t1 = r.string("time_end");
  const auto lat = r.number("latitude_deg", -90, 90);
  const auto lon = r.number("longitude_deg", -180, 180);
  const auto elev = r.number("elevation_m", -1000, 20000);
  s.sun.temperature_K = r.number_or("temperature_K", 5800, 0, 100000, true);
  if (z && (t0 || t1 || lat || lon || elev))
    throw InputError(r.at(nullptr) + "give zenith_deg or a time window and place, not both");
  if (z) {
    s.sun.zenith_min_deg = z->first;
    s.sun.zenith_max_deg = z->second;
    if (!(z->second < 90))
      throw InputError(r.at(nullptr) + "the sun must be above the horizon (zenith < 90 deg)");
  } else {
    if (!t0 || !t1 || !lat || !lon)
      throw InputError(r.at(nullptr) +
                       "need zenith_deg, or time_start, time_end, latitude_deg and longitude_deg");
    s.sun.from_time = true;
    s.sun.time_start = *t0;
    s.sun.time_end = *t1;
    s.sun.latitude_deg = *lat;
    s.sun.longitude_deg = *lon;
    s.sun.elevation_m = elev.value_or(0.0);
  }
  r.finish();
}

// [view] and [terrain]: the attitude limits and the facet tilts.
void read_view_and_terrain(const toml::table& root, const std::string& source, Scene& s) {
  if (const toml::table* view = subtable(root, "view", source)) {
    Reader r(*view, source, "view");
    s.fov_deg = r.number_or("fov_deg", 0, 0, 170);
    s.roll_max_deg = r.number_or("roll_max_deg", 0, 0, 80);
    s.pitch_max_deg = r.number_or("pitch_max_deg", 0, 0, 80);
    r.finish();
  }
  if (const toml::table* terrain = subtable(root, "terrain", source)) {
    Reader r(*terrain, source, "terrain");
    s.tilt_max_deg = r.number_or("tilt_max_deg", 0, 0, 80);
    s.normal_margin_deg = r.number_or("normal_margin_deg", 0.25, 0, 5);
    r.finish();
  }
}

// [site] file = "...": the pack's path (read once the materials are known).
void read_site_file(const toml::table& root, const std::string& source, const PathResolver& resolve,
                    Scene& s) {
  const toml::table* site = subtable(root, "site", source);
  if (site == nullptr) return;
  Reader r(*site, source, "site");
  const auto file = r.string("file");
  if (!file) throw InputError(r.at(nullptr) + "missing 'file' (a site pack, `brdf site`)");
  r.finish();
  const toml::table* terrain = subtable(root, "terrain", source);
  if (terrain != nullptr && terrain->contains("tilt_max_deg"))
    throw InputError(r.at(nullptr) +
                     "give [terrain] tilt_max_deg or [site], not both: the site's normals set "
                     "the facet tilts");
  s.site_file = resolve(*file);
}

// The sun's directions over the flight, for the site's incidence ranges.
SunBox sun_box(const GeometryDomain& d) {
  SunBox box;
  box.zenith_lo_deg = d.sun_zenith_min_deg;
  box.zenith_hi_deg = d.sun_zenith_max_deg;
  box.any_azimuth = !d.sun_azimuth_known;
  box.azimuth_lo_deg = d.sun_azimuth_lo_deg;
  box.azimuth_hi_deg = d.sun_azimuth_hi_deg;
  return box;
}

// The per-material domains from the pack; the materials without a cell are dropped.
void apply_site(const std::string& source, Scene& s) {
  if (s.site_file.empty()) return;
  const GeometryDomain flat = derive_domain(s);  // the sun's range and the view bound
  std::unique_ptr<site::SiteReader> pack;
  try {
    pack = site::SiteReader::open(s.site_file);
  } catch (const lut::FormatError& e) { throw InputError(source + ": [site] " + e.what()); }
  std::vector<std::string> names;
  for (const auto& m : s.materials) names.push_back(m.name);
  auto domain = std::make_shared<SiteDomain>(
      site_domain(*pack, names, sun_box(flat), flat.view_zenith_max_deg, source));
  std::vector<SceneMaterial> present;
  for (auto& m : s.materials)
    if (std::find(domain->absent.begin(), domain->absent.end(), m.name) == domain->absent.end())
      present.push_back(std::move(m));
  s.materials = std::move(present);
  s.tilt_max_deg = domain->tilt_max_deg;
  s.site = std::move(domain);
}

// [atmosphere]: inline per-band values or spectral files (their per-band values come later).
void read_atmosphere(const toml::table& root, const std::string& source,
                     const PathResolver& resolve, Scene& s) {
  const std::size_t nb = s.bands.size();
  s.transmission.assign(nb, 1.0);
  s.path_radiance.assign(nb, 0.0);
  const toml::table* atm = subtable(root, "atmosphere", source);
  if (atm == nullptr) return;
  Reader r(*atm, source, "atmosphere");
  s.T_atm_K = r.number_or("T_atm_K", 250, 0, 10000);
  if (auto v = r.per_band("transmission", nb, 0, 1, true)) s.transmission = *v;
  if (auto v = r.per_band("path_radiance", nb, 0, 1e6)) s.path_radiance = *v;
  if (auto v = r.per_band("downwelling", nb, 0, 1e6)) s.downwelling = *v;
  if (auto v = r.per_band("solar_irradiance", nb, 0, 1e6)) s.solar_irradiance = *v;
  read_atmosphere_files(r, *atm, source, resolve, s);
  r.finish();
}

// [temperature] and [budget].
void read_temperature_and_budget(const toml::table& root, const std::string& source, Scene& s) {
  if (const toml::table* temp = subtable(root, "temperature", source)) {
    Reader r(*temp, source, "temperature");
    if (auto o = r.range("object_K", 1, 5000)) {
      s.object_T_lo_K = o->first;
      s.object_T_hi_K = o->second;
    }
    if (auto t = r.range("table_K", 1, 5000)) {
      s.table_T_lo_K = t->first;
      s.table_T_hi_K = t->second;
    }
    if (!(s.object_T_lo_K < s.object_T_hi_K))
      throw InputError(r.at(nullptr) + "object_K must be a range [min, max] with min < max");
    if (s.table_T_lo_K > s.object_T_lo_K || s.table_T_hi_K < s.object_T_hi_K)
      throw InputError(r.at(nullptr) + "table_K must contain object_K");
    r.finish();
  }
  if (const toml::table* budget = subtable(root, "budget", source)) {
    Reader r(*budget, source, "budget");
    s.budget_bt_K = r.number_or("bt_K", 0.01, 0, 100, true);
    s.budget_relative_radiance = r.number_or("relative_radiance", 1e-3, 0, 1, true);
    s.glint_threshold = r.number_or("glint_threshold", 0.1, 0, 1, true);
    r.finish();
  }
}

// One [[material]]: its name and model file, loaded and evaluated once at every band centre.
SceneMaterial read_material(const toml::node& e, const std::string& source,
                            const PathResolver& resolve, const std::vector<double>& centres,
                            const Scene& s) {
  Reader r(*e.as_table(), source, "material");
  SceneMaterial m;
  const auto name = r.string("name");
  const auto model = r.string("model");
  if (!name || name->empty()) throw InputError(r.at(&e) + "missing 'name'");
  if (!model)
    throw InputError(r.at(&e) + "material '" + *name + "': missing 'model' (a model file)");
  r.finish();
  for (const auto& other : s.materials)
    if (other.name == *name) throw InputError(r.at(&e) + "material '" + *name + "' appears twice");
  m.name = *name;
  m.model_path = resolve(*model);
  m.model_text = read_text(m.model_path, "model file");
  try {
    m.model = std::shared_ptr<const phys::BrdfModel>(
        io::make_model(io::read_model_file(m.model_path), centres));
    for (const double c : centres) m.model->eval(phys::scatter_geometry_deg(30, 0, 20, 180), c);
  } catch (const InputError& ex) {
    throw InputError(source + ": material '" + m.name + "': " + ex.what());
  }
  return m;
}

void read_materials(const toml::table& root, const std::string& source, const PathResolver& resolve,
                    Scene& s) {
  const toml::node* mats = root.get("material");
  if (mats == nullptr || !mats->is_array_of_tables() || mats->as_array()->empty())
    throw InputError(source + ": need at least one [[material]] table");
  std::vector<double> centres;
  for (const auto& b : s.bands) centres.push_back(b.center_um);
  for (const auto& e : *mats->as_array())
    s.materials.push_back(read_material(e, source, resolve, centres, s));
  if (s.materials.size() > 255) throw InputError(source + ": more than 255 materials");
}

// The per-band atmosphere from its spectral files, at the scene's sun zenith range.
void apply_atmosphere_files(const std::string& source, Scene& s) {
  if (!s.atmosphere) return;
  double z_lo = s.sun.zenith_min_deg, z_hi = s.sun.zenith_max_deg;
  if (s.sun.from_time) {
    const GeometryDomain d = derive_domain(s);
    z_lo = d.sun_zenith_min_deg;
    z_hi = d.sun_zenith_max_deg;
  }
  try {
    apply_atmosphere(s, z_lo, z_hi);
  } catch (const InputError& e) { throw InputError(source + ": [atmosphere] " + e.what()); }
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& source, const std::string& base_dir) {
  const toml::table root = parse_toml(text, source);
  const PathResolver resolve(base_dir);
  Scene s;
  s.source = source;
  s.text = text;
  Reader top(root, source, "");
  s.name = top.string("name").value_or(std::filesystem::path(source).stem().string());
  read_sensor(root, source, resolve, s);
  read_sun(root, source, s);
  read_view_and_terrain(root, source, s);
  read_site_file(root, source, resolve, s);
  read_atmosphere(root, source, resolve, s);
  read_temperature_and_budget(root, source, s);
  read_materials(root, source, resolve, s);
  apply_atmosphere_files(source, s);
  apply_site(source, s);
  top.finish({"sensor", "sun", "view", "terrain", "site", "atmosphere", "temperature", "budget",
              "material"});
  return s;
}

}  // namespace brdf::bake
