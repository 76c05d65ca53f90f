#include "lut/site/georef.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace brdf::site {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A point of the ray in patch space: p, q in cell units from cell (0, 0)'s centre, h in m.
struct PatchPoint {
  double p, q, h;
};

// The chord between two exact points of the ray's image in patch space, t in [0, 1].
struct Chord {
  PatchPoint a, b;
  double p(double t) const { return a.p + (b.p - a.p) * t; }
  double q(double t) const { return a.q + (b.q - a.q) * t; }
  double h(double t) const { return a.h + (b.h - a.h) * t; }
};

class RayImage {
 public:
  RayImage(const SiteReader& site, const Ray& ray) : site_(site), o_(ray.origin_ecef_m) {
    const double n = std::sqrt(ray.direction_ecef[0] * ray.direction_ecef[0] +
                               ray.direction_ecef[1] * ray.direction_ecef[1] +
                               ray.direction_ecef[2] * ray.direction_ecef[2]);
    for (int k = 0; k < 3; ++k) d_[k] = ray.direction_ecef[k] / n;
  }
  bool valid_direction() const { return std::isfinite(d_[0] + d_[1] + d_[2]); }
  Vec3 ecef_at(double s) const { return {o_[0] + s * d_[0], o_[1] + s * d_[1], o_[2] + s * d_[2]}; }
  // dh/ds at distance s: the ellipsoid normal at the point's foot, dotted with the direction.
  double height_rate(double s) const {
    const Geodetic g = ecef_to_geodetic(ecef_at(s));
    return rate_along(enu_basis(g.lat_deg, g.lon_deg)[2]);
  }
  double rate_along(const Vec3& up) const { return up[0] * d_[0] + up[1] * d_[1] + up[2] * d_[2]; }
  PatchPoint at(double s) const {
    const Geodetic g = ecef_to_geodetic(ecef_at(s));
    const auto xy = site_.frame().grid_of(g.lat_deg, g.lon_deg);
    const SiteGrid& grid = site_.grid();
    return {(xy[0] - grid.x0_m) / grid.cell_m, (xy[1] - grid.y0_m) / grid.cell_m, g.height_m};
  }

 private:
  const SiteReader& site_;
  Vec3 o_, d_{};
};

// The part [t0, t1] of the chord inside the patch domain [0, nx-1] x [0, ny-1] (Liang-Barsky),
// or nothing.
std::optional<std::array<double, 2>> clip_to_domain(const Chord& c, double p_hi, double q_hi) {
  double t0 = 0, t1 = 1;
  auto clip = [&](double start, double delta, double lo, double hi) {
    if (delta == 0.0) return start >= lo && start <= hi;
    double ta = (lo - start) / delta, tb = (hi - start) / delta;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    return t0 <= t1;
  };
  if (!clip(c.a.p, c.b.p - c.a.p, 0.0, p_hi) || !clip(c.a.q, c.b.q - c.a.q, 0.0, q_hi))
    return std::nullopt;
  return std::array<double, 2>{t0, t1};
}

// Walks the cells of side `cell` (indices i in [i_lo, i_hi], j in [j_lo, j_hi]) that the chord
// crosses between t0 and t1, in order (Amanatides & Woo). visit(i, j, ta, tb) returns true to
// stop; walk returns whether a visit stopped it.
template <class Visit>
bool walk_cells(const Chord& c, double t0, double t1, double cell, long i_lo, long i_hi, long j_lo,
                long j_hi, Visit&& visit) {
  const double dp = c.b.p - c.a.p, dq = c.b.q - c.a.q;
  long i = std::clamp(static_cast<long>(std::floor(c.p(t0) / cell)), i_lo, i_hi);
  long j = std::clamp(static_cast<long>(std::floor(c.q(t0) / cell)), j_lo, j_hi);
  const long si = dp > 0 ? 1 : -1, sj = dq > 0 ? 1 : -1;
  auto next_boundary = [&](long idx, double start, double delta) {
    if (delta == 0.0) return kInf;
    const double edge =
        (delta > 0 ? static_cast<double>(idx + 1) : static_cast<double>(idx)) * cell;
    return (edge - start) / delta;
  };
  double ti = next_boundary(i, c.a.p, dp), tj = next_boundary(j, c.a.q, dq);
  const double di = dp == 0.0 ? kInf : cell / std::fabs(dp);
  const double dj = dq == 0.0 ? kInf : cell / std::fabs(dq);
  double ta = t0;
  for (;;) {
    const double tb = std::max(ta, std::min({ti, tj, t1}));
    if (visit(i, j, ta, tb)) return true;
    if (tb >= t1) return false;
    if (ti <= tj) {
      i += si;
      ti += di;
    } else {
      j += sj;
      tj += dj;
    }
    if (i < i_lo || i > i_hi || j < j_lo || j > j_hi) return false;
    ta = tb;
  }
}

// The first tau in [0, tau_max] with A tau^2 + B tau + C <= 0, given the quadratic's
// coefficients (C = its value at 0). Roots in the form that does not cancel
// (q = -(B + sign(B) sqrt(disc)) / 2, roots q / A and C / q).
std::optional<double> first_root(double a, double b, double c, double tau_max) {
  if (c <= 0.0) return 0.0;  // enters the patch on or below the surface
  const double f_end = (a * tau_max + b) * tau_max + c;
  std::optional<double> found;
  // Guard: a (numerically) linear f; the quadratic term below 1e-12 of the others over the
  // interval would only lose digits in the root formula.
  if (std::fabs(a) * tau_max * tau_max <= 1e-12 * (std::fabs(b) * tau_max + std::fabs(c))) {
    if (b < 0.0) {
      const double tau = -c / b;
      if (tau <= tau_max) found = tau;
    }
  } else {
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      double r1 = q / a, r2 = q != 0.0 ? c / q : r1;
      if (r1 > r2) std::swap(r1, r2);
      if (r1 >= 0.0 && r1 <= tau_max)
        found = r1;
      else if (r2 >= 0.0 && r2 <= tau_max)
        found = r2;
    }
  }
  // Guard: rounding may put a root just outside the interval while f(tau_max) <= 0.
  if (!found && f_end <= 0.0) found = tau_max;
  return found;
}

enum class PatchResult { kMiss, kHit, kNoData };

}  // namespace

const char* hit_status_name(HitStatus s) {
  switch (s) {
    case HitStatus::kHit: return "hit";
    case HitStatus::kOffSite: return "off site";
    case HitStatus::kNoData: return "no data";
  }
  return "unknown";
}

Ray ray_from_enu(const SiteReader& site, const Vec3& origin_enu_m, const Vec3& direction_enu) {
  return {site.frame().enu_to_ecef(origin_enu_m), site.frame().enu_dir_to_ecef(direction_enu)};
}

std::uint32_t azimuth_sector(double azimuth_deg, std::uint32_t sectors) {
  const double width = 360.0 / sectors;
  double a = std::fmod(azimuth_deg + 0.5 * width, 360.0);
  if (a < 0) a += 360.0;
  return std::min(static_cast<std::uint32_t>(a / width), sectors - 1);
}

bool terrain_shadowed(const CellAttributes& cell, double sun_azimuth_deg,
                      double sun_elevation_deg) {
  if (!(sun_elevation_deg >= 0.0)) return true;
  if (cell.sectors == 0) return false;
  const std::uint32_t k = azimuth_sector(sun_azimuth_deg, cell.sectors);
  return sun_elevation_deg < decode_horizon(cell.horizon[k]);
}

namespace {

// Every point of the site's volume lies within r of its centre C: a ray from O can reach it only
// before s_max = |O - C| + r.
double farthest_reach_m(const SiteReader& site, const Vec3& o) {
  const SiteGrid& g = site.grid();
  const double p_hi = g.nx - 1.0, q_hi = g.ny - 1.0;
  const double h_top = static_cast<double>(site.height_max_m());
  const double h_bottom = static_cast<double>(site.height_min_m());
  const double half_x = 0.5 * p_hi * g.cell_m, half_y = 0.5 * q_hi * g.cell_m;
  const double half_diag = std::hypot(half_x, half_y);
  const auto centre_ll = site.frame().geodetic_of_grid(g.x0_m + half_x, g.y0_m + half_y);
  const double h_mid = 0.5 * (h_bottom + h_top);
  const Vec3 centre = geodetic_to_ecef({centre_ll[0], centre_ll[1], h_mid});
  const double r =
      half_diag + 0.5 * (h_top - h_bottom) + half_diag * half_diag / kMinCurvatureRadius_m + 10.0;
  return std::hypot(o[0] - centre[0], o[1] - centre[1], o[2] - centre[2]) + r;
}

GroundHit intersect_impl(const SiteReader& site, const Ray& ray, const RayOrigin* origin);

}  // namespace

RayOrigin ray_origin(const SiteReader& site, const Vec3& origin_ecef_m) {
  RayOrigin o;
  o.ecef_m = origin_ecef_m;
  // As RayImage::at(0) and height_rate(0): the same conversions of the same point.
  const Geodetic g = ecef_to_geodetic(origin_ecef_m);
  const auto xy = site.frame().grid_of(g.lat_deg, g.lon_deg);
  const SiteGrid& grid = site.grid();
  o.p = (xy[0] - grid.x0_m) / grid.cell_m;
  o.q = (xy[1] - grid.y0_m) / grid.cell_m;
  o.h_m = g.height_m;
  o.up = enu_basis(g.lat_deg, g.lon_deg)[2];
  o.s_max_m = farthest_reach_m(site, origin_ecef_m);
  return o;
}

GroundHit intersect(const SiteReader& site, const Ray& ray) {
  return intersect_impl(site, ray, nullptr);
}

GroundHit intersect(const SiteReader& site, const Ray& ray, const RayOrigin& origin) {
  return intersect_impl(site, ray, &origin);
}

namespace {

GroundHit intersect_impl(const SiteReader& site, const Ray& ray, const RayOrigin* origin) {
  GroundHit out;
  const RayImage image(site, ray);
  if (!image.valid_direction()) return out;
  const SiteGrid& g = site.grid();
  const double p_hi = g.nx - 1.0, q_hi = g.ny - 1.0;
  const double h_top = static_cast<double>(site.height_max_m());
  const long tiles_x = g.tiles_x(), tiles_y = g.tiles_y();
  const double t_cells = g.tile_cells;

  const double s_max = origin ? origin->s_max_m : farthest_reach_m(site, ray.origin_ecef_m);

  auto patch = [&](const Tile& tile, const Chord& c, long i, long j, double ta,
                   double tb) -> std::pair<PatchResult, double> {
    const std::uint32_t t = g.tile_cells;
    const std::size_t li = static_cast<std::size_t>(i - static_cast<long>(tile.ti * t));
    const std::size_t lj = static_cast<std::size_t>(j - static_cast<long>(tile.tj * t));
    const float* row0 = tile.height_m.data() + lj * (t + 1) + li;
    const float* row1 = row0 + (t + 1);
    const double h00 = row0[0], h10 = row0[1], h01 = row1[0], h11 = row1[1];
    const double ray_lo = std::min(c.h(ta), c.h(tb));
    if (std::isnan(h00 + h10 + h01 + h11)) {
      const bool reachable =
          ray_lo <= static_cast<double>(site.tile_max_m(tile.ti, tile.tj)) + kChordError_m;
      return {reachable ? PatchResult::kNoData : PatchResult::kMiss, 0.0};
    }
    if (ray_lo > std::max({h00, h10, h01, h11})) return {PatchResult::kMiss, 0.0};
    // Height of the ray above the surface along tau = t - ta: with u = u_a + du tau, v likewise,
    // f = z_a + dz tau - (e u + n v + k u v), e = h10 - h00, n = h01 - h00, k = h11 - h10 - h01 + h00.
    const double du = c.b.p - c.a.p, dv = c.b.q - c.a.q, dz = c.b.h - c.a.h;
    const double ua = c.p(ta) - static_cast<double>(i), va = c.q(ta) - static_cast<double>(j);
    const double za = c.h(ta) - h00;
    const double e = h10 - h00, n = h01 - h00, k = h11 - h10 - h01 + h00;
    const double qa = -k * du * dv;
    const double qb = dz - e * du - n * dv - k * (ua * dv + va * du);
    const double qc = za - e * ua - n * va - k * ua * va;
    const auto tau = first_root(qa, qb, qc, tb - ta);
    if (!tau) return {PatchResult::kMiss, 0.0};
    return {PatchResult::kHit, ta + *tau};
  };

  auto finish = [&](const Chord& c, double s1, double s2, double t, long i, long j) {
    const double pp = std::clamp(c.p(t), 0.0, p_hi), qq = std::clamp(c.q(t), 0.0, q_hi);
    const double u = std::clamp(pp - static_cast<double>(i), 0.0, 1.0);
    const double v = std::clamp(qq - static_cast<double>(j), 0.0, 1.0);
    const auto c00 = site.cell(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
    const auto c10 = site.cell(static_cast<std::uint32_t>(i + 1), static_cast<std::uint32_t>(j));
    const auto c01 = site.cell(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j + 1));
    const auto c11 =
        site.cell(static_cast<std::uint32_t>(i + 1), static_cast<std::uint32_t>(j + 1));
    const double h = (1 - u) * (1 - v) * c00.height_m + u * (1 - v) * c10.height_m +
                     (1 - u) * v * c01.height_m + u * v * c11.height_m;
    out.status = HitStatus::kHit;
    out.range_m = s1 + t * (s2 - s1);
    out.x_m = g.x0_m + pp * g.cell_m;
    out.y_m = g.y0_m + qq * g.cell_m;
    const auto ll = site.frame().geodetic_of_grid(out.x_m, out.y_m);
    out.geodetic = {ll[0], ll[1], h};
    out.ecef_m = geodetic_to_ecef(out.geodetic);
    out.enu_m = site.frame().ecef_to_enu(out.ecef_m);
    // The cell whose square holds the point: nearest centre, ties to the larger index.
    out.cell_i = static_cast<std::uint32_t>(std::min(std::floor(pp + 0.5), p_hi));
    out.cell_j = static_cast<std::uint32_t>(std::min(std::floor(qq + 0.5), q_hi));
    out.cell = (out.cell_i == i ? (out.cell_j == j ? c00 : c01) : (out.cell_j == j ? c10 : c11));
  };

  // One chord: tiles, then patches. Returns true when the ray's fate is decided.
  auto walk_chord = [&](const Chord& c, double s1, double s2) -> bool {
    if (std::min(c.a.h, c.b.h) - kChordError_m > h_top) return false;
    const auto span = clip_to_domain(c, p_hi, q_hi);
    if (!span) return false;
    bool decided = false;
    walk_cells(
        c, (*span)[0], (*span)[1], t_cells, 0, tiles_x - 1, 0, tiles_y - 1,
        [&](long ti, long tj, double ta, double tb) {
          const auto uti = static_cast<std::uint32_t>(ti), utj = static_cast<std::uint32_t>(tj);
          if (std::min(c.h(ta), c.h(tb)) - kChordError_m >
              static_cast<double>(site.tile_max_m(uti, utj)))
            return false;
          const auto tile = site.tile(uti, utj);
          const long i0 = ti * static_cast<long>(g.tile_cells),
                     j0 = tj * static_cast<long>(g.tile_cells);
          const long i1 =
              std::min(i0 + static_cast<long>(g.tile_cells), static_cast<long>(g.nx) - 1) - 1;
          const long j1 =
              std::min(j0 + static_cast<long>(g.tile_cells), static_cast<long>(g.ny) - 1) - 1;
          if (i1 < i0 || j1 < j0) return false;
          return walk_cells(c, ta, tb, 1.0, i0, i1, j0, j1,
                            [&](long i, long j, double pa, double pb) {
                              const auto [result, t] = patch(*tile, c, i, j, pa, pb);
                              if (result == PatchResult::kMiss) return false;
                              if (result == PatchResult::kNoData) {
                                out.status = HitStatus::kNoData;
                                out.range_m = s1 + pa * (s2 - s1);
                              } else {
                                finish(c, s1, s2, t, i, j);
                              }
                              decided = true;
                              return true;
                            });
        });
    return decided;
  };

  double s = 0.0;
  PatchPoint a = origin ? PatchPoint{origin->p, origin->q, origin->h_m} : image.at(0.0);
  while (s < s_max) {
    // Above the site, jump to where the ray can first reach its top: the geodetic height is the
    // signed distance to the ellipsoid, a convex function along a line, so it stays above its
    // tangent h(s) + h'(s) ds (and a ray rising above the site never comes back).
    if (a.h > h_top + kCoarseChordError_m) {
      const double rate = origin && s == 0.0 ? image.rate_along(origin->up) : image.height_rate(s);
      if (!(rate < 0.0)) return out;
      const double s_jump = s + (a.h - h_top) / -rate;
      if (s_jump >= s_max) return out;
      if (s_jump > s) {
        s = s_jump;
        a = image.at(s);
      }
    }
    const double s_next = std::min(s + kCoarseStep_m, s_max);
    const PatchPoint b = image.at(s_next);
    const bool above = std::min(a.h, b.h) - kCoarseChordError_m > h_top;
    // h along a straight line is convex in the distance: rising above the site, it stays above.
    if (above && b.h > a.h) return out;
    if (!above) {
      const int n_fine = std::max(1, static_cast<int>(std::ceil((s_next - s) / kFineStep_m)));
      PatchPoint fa = a;
      for (int k = 1; k <= n_fine; ++k) {
        const double s1 = s + (s_next - s) * (k - 1) / n_fine;
        const double s2 = k == n_fine ? s_next : s + (s_next - s) * k / n_fine;
        const PatchPoint fb = k == n_fine ? b : image.at(s2);
        if (walk_chord(Chord{fa, fb}, s1, s2)) return out;
        fa = fb;
      }
    }
    s = s_next;
    a = b;
  }
  return out;
}

}  // namespace

}  // namespace brdf::site
