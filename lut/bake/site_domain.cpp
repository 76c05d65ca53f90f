#include "lut/bake/site_domain.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_set>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/site/site_pack.h"

namespace brdf::bake {

using phys::InputError;
using phys::kDegToRad;
using phys::kRadToDeg;

namespace {

// Outward margin on every site-derived angle: the rounding of the decoded normal and of the
// facet-frame arithmetic of the per-line correction (far below it: ~1e-5 deg).
constexpr double kMarginDeg = 0.02;
// Tilt histogram bins (for the reported 99th percentile).
constexpr double kTiltBinDeg = 0.01;
constexpr int kTiltBins = 9001;

double wrap360(double deg) {
  const double w = std::fmod(deg, 360.0);
  return w < 0 ? w + 360.0 : w;
}

bool on_arc(double azimuth_deg, const SunBox& sun) {
  if (sun.any_azimuth) return true;
  const double length = wrap360(sun.azimuth_hi_deg - sun.azimuth_lo_deg);
  return wrap360(azimuth_deg - sun.azimuth_lo_deg) <= length;
}

// On the sun meridian at azimuth offset dphi from the normal's aspect, cos(angle) =
// cos t cos z + sin t sin z cos dphi = R cos(z - zeta): the largest and smallest value over
// z in [z_lo, z_hi] (rad).
struct CosRange {
  double lo, hi;
};
CosRange meridian_cos_range(double tilt_rad, double dphi_rad, double z_lo, double z_hi) {
  const double a = std::cos(tilt_rad), b = std::sin(tilt_rad) * std::cos(dphi_rad);
  const double r = std::hypot(a, b), zeta = std::atan2(b, a);
  const double nearest = std::clamp(zeta, z_lo, z_hi);
  return {r * std::min(std::cos(z_lo - zeta), std::cos(z_hi - zeta)), r * std::cos(nearest - zeta)};
}

double acos_deg(double c) { return std::acos(std::clamp(c, -1.0, 1.0)) * kRadToDeg; }

}  // namespace

AngleRange incidence_range(double tilt_deg, double aspect_deg, const SunBox& sun) {
  const double z_lo = sun.zenith_lo_deg * kDegToRad, z_hi = sun.zenith_hi_deg * kDegToRad;
  const double t = tilt_deg * kDegToRad;
  AngleRange r;
  // Nearest sun direction: on the normal's own meridian when the arc holds its aspect (then
  // |z - t|), else on one of the arc's edges (for a fixed zenith, cos(phi - aspect) is largest
  // at an edge of an arc that does not hold the aspect).
  if (on_arc(aspect_deg, sun)) {
    r.lo_deg = std::max({0.0, sun.zenith_lo_deg - tilt_deg, tilt_deg - sun.zenith_hi_deg});
  } else {
    const double c0 =
        meridian_cos_range(t, (sun.azimuth_lo_deg - aspect_deg) * kDegToRad, z_lo, z_hi).hi;
    const double c1 =
        meridian_cos_range(t, (sun.azimuth_hi_deg - aspect_deg) * kDegToRad, z_lo, z_hi).hi;
    r.lo_deg = acos_deg(std::max(c0, c1));
  }
  // Farthest: on the opposite meridian (t + z_hi, the triangle inequality's bound) when the arc
  // holds it, else on an edge.
  if (on_arc(aspect_deg + 180.0, sun)) {
    r.hi_deg = std::min(180.0, tilt_deg + sun.zenith_hi_deg);
  } else {
    const double c0 =
        meridian_cos_range(t, (sun.azimuth_lo_deg - aspect_deg) * kDegToRad, z_lo, z_hi).lo;
    const double c1 =
        meridian_cos_range(t, (sun.azimuth_hi_deg - aspect_deg) * kDegToRad, z_lo, z_hi).lo;
    r.hi_deg = acos_deg(std::min(c0, c1));
  }
  return r;
}

namespace {

// What one material's cells add up to while the tiles are read.
struct MaterialAccumulator {
  std::uint64_t cells = 0;
  std::vector<std::uint64_t> tilt_histogram = std::vector<std::uint64_t>(kTiltBins, 0);
  std::unordered_set<std::uint32_t> normals;  // distinct Q1.15 (east, north) codes
};

std::uint32_t normal_key(std::int16_t e, std::int16_t n) {
  return (std::uint32_t{static_cast<std::uint16_t>(e)} << 16) | static_cast<std::uint16_t>(n);
}

struct FacetAngles {
  double tilt_deg, aspect_deg;
};
FacetAngles facet_angles(std::uint32_t key) {
  const double e = site::decode_normal_component(static_cast<std::int16_t>(key >> 16));
  const double n = site::decode_normal_component(static_cast<std::int16_t>(key & 0xffffu));
  const double up = std::sqrt(std::max(0.0, 1.0 - e * e - n * n));
  return {std::atan2(std::hypot(e, n), up) * kRadToDeg, std::atan2(e, n) * kRadToDeg};
}

// Pack material index -> scene material index; InputError for a pack material the scene lacks.
std::vector<int> match_materials(const site::SiteReader& pack,
                                 const std::vector<std::string>& materials,
                                 const std::string& source) {
  std::vector<int> to_scene;
  std::string missing;
  for (const auto& name : pack.material_names()) {
    const auto it = std::find(materials.begin(), materials.end(), name);
    to_scene.push_back(it == materials.end() ? -1 : static_cast<int>(it - materials.begin()));
    if (it == materials.end()) missing += (missing.empty() ? "" : ", ") + name;
  }
  if (!missing.empty())
    throw InputError(source + ": [site] " + pack.path() +
                     " names material(s) the scene lacks: " + missing +
                     " (add them as [[material]] or map their codes to none in the classes file)");
  return to_scene;
}

// Every tile once: per pack material, its cells' tilts and distinct normals.
void accumulate_cells(const site::SiteReader& pack, std::vector<MaterialAccumulator>& acc,
                      SiteDomain& out) {
  const site::SiteGrid& g = pack.grid();
  const std::uint32_t tc = g.tile_cells;
  for (std::uint32_t tj = 0; tj < g.tiles_y(); ++tj)
    for (std::uint32_t ti = 0; ti < g.tiles_x(); ++ti) {
      const auto tile = pack.tile(ti, tj);
      const std::uint32_t ni = std::min(tc, g.nx - ti * tc), nj = std::min(tc, g.ny - tj * tc);
      for (std::uint32_t j = 0; j < nj; ++j)
        for (std::uint32_t i = 0; i < ni; ++i) {
          const std::size_t k = std::size_t{j} * tc + i;
          const std::uint8_t m = tile->material[k];
          if (std::isnan(tile->height_m[std::size_t{j} * (tc + 1) + i])) {
            ++out.hole_cells;
            continue;
          }
          if (m == site::kMaterialNone || m >= acc.size()) {
            ++out.none_cells;
            continue;
          }
          const std::uint32_t key = normal_key(tile->normal_e[k], tile->normal_n[k]);
          MaterialAccumulator& a = acc[m];
          ++a.cells;
          a.normals.insert(key);
          const int bin = static_cast<int>(facet_angles(key).tilt_deg / kTiltBinDeg);
          ++a.tilt_histogram[std::clamp(bin, 0, kTiltBins - 1)];
        }
    }
}

double histogram_quantile(const std::vector<std::uint64_t>& h, std::uint64_t total, double q) {
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < h.size(); ++b) {
    seen += h[b];
    if (seen >= rank && seen > 0) return (static_cast<double>(b) + 1.0) * kTiltBinDeg;
  }
  return 0.0;
}

std::string fmt(double v, int precision = 2) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(precision);
  os << v;
  return os.str();
}

// One material's domain from its cells: the union over its distinct normals.
SiteMaterialDomain material_domain(const std::string& name, const MaterialAccumulator& a,
                                   const SunBox& sun, double view_zenith_max_deg) {
  SiteMaterialDomain d;
  d.name = name;
  d.cells = a.cells;
  d.theta_i_lo_deg = std::numeric_limits<double>::infinity();
  d.theta_i_hi_deg = -std::numeric_limits<double>::infinity();
  for (const std::uint32_t key : a.normals) {
    const FacetAngles f = facet_angles(key);
    const AngleRange r = incidence_range(f.tilt_deg, f.aspect_deg, sun);
    d.theta_i_lo_deg = std::min(d.theta_i_lo_deg, r.lo_deg);
    d.theta_i_hi_deg = std::max(d.theta_i_hi_deg, r.hi_deg);
    d.tilt_max_deg = std::max(d.tilt_max_deg, f.tilt_deg);
  }
  d.tilt_p99_deg = std::min(d.tilt_max_deg, histogram_quantile(a.tilt_histogram, a.cells, 0.99));
  d.theta_i_lo_deg = std::max(0.0, d.theta_i_lo_deg - kMarginDeg);
  d.theta_i_hi_deg += kMarginDeg;
  d.theta_s_hi_deg = d.tilt_max_deg + view_zenith_max_deg + kMarginDeg;
  d.line = "material " + name + ": " + std::to_string(a.cells) +
           " cells, facet tilt <= " + fmt(d.tilt_max_deg) + " deg (99th percentile " +
           fmt(d.tilt_p99_deg) + " deg) -> theta_i " + fmt(d.theta_i_lo_deg) + ".." +
           fmt(d.theta_i_hi_deg) + " deg, theta_s <= " + fmt(d.theta_s_hi_deg) +
           " deg: the largest tilt of its cells (every pixel on them stays inside the domain), "
           "with the sun's " +
           (sun.any_azimuth ? std::string("zenith range at any azimuth")
                            : "zenith and azimuth range (" + fmt(sun.azimuth_lo_deg, 1) + ".." +
                                  fmt(sun.azimuth_hi_deg, 1) + " deg)") +
           " and any heading";
  return d;
}

}  // namespace

SiteDomain site_domain(const site::SiteReader& pack, const std::vector<std::string>& materials,
                       const SunBox& sun, double view_zenith_max_deg, const std::string& source) {
  SiteDomain out;
  out.file = pack.path();
  const std::vector<int> to_scene = match_materials(pack, materials, source);
  std::vector<MaterialAccumulator> acc(pack.material_names().size());
  accumulate_cells(pack, acc, out);
  std::vector<const MaterialAccumulator*> by_scene(materials.size(), nullptr);
  for (std::size_t m = 0; m < acc.size(); ++m)
    if (acc[m].cells > 0) by_scene[static_cast<std::size_t>(to_scene[m])] = &acc[m];
  for (std::size_t s = 0; s < materials.size(); ++s) {
    if (by_scene[s] == nullptr) {
      out.absent.push_back(materials[s]);
      out.lines.push_back("material " + materials[s] + ": no cell of " + pack.path() +
                          " holds it: not baked");
      continue;
    }
    out.materials.push_back(material_domain(materials[s], *by_scene[s], sun, view_zenith_max_deg));
    out.lines.push_back(out.materials.back().line);
  }
  if (out.materials.empty())
    throw InputError(source + ": [site] " + pack.path() +
                     ": no material of the scene lies on the site (nothing to bake)");
  out.theta_i_lo_deg = std::numeric_limits<double>::infinity();
  for (const auto& d : out.materials) {
    out.theta_i_lo_deg = std::min(out.theta_i_lo_deg, d.theta_i_lo_deg);
    out.theta_i_hi_deg = std::max(out.theta_i_hi_deg, d.theta_i_hi_deg);
    out.theta_s_hi_deg = std::max(out.theta_s_hi_deg, d.theta_s_hi_deg);
    out.tilt_max_deg = std::max(out.tilt_max_deg, d.tilt_max_deg);
  }
  out.lines.push_back(
      "table domain: the envelope of the materials' domains (one domain per table, which every "
      "material's axes cover); " +
      std::to_string(out.none_cells) + " cells of material none and " +
      std::to_string(out.hole_cells) + " DEM holes need no correction");
  return out;
}

}  // namespace brdf::bake
