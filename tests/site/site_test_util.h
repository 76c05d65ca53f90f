#pragma once
// Test helpers for the site suite: an independent WGS-84 geodesy (a different algorithm from
// lut/site/geodesy.cpp: latitude by fixed-point iteration, the grid by the closed-form
// ellipsoidal orthographic formulas of PROJ's documentation), synthetic site contents from an
// analytic height field, and temporary paths.
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <string>
#include <unistd.h>

#include "lut/site/site_pack.h"

namespace brdf::site::test {

inline constexpr double kA = 6378137.0;
inline constexpr double kF = 1.0 / 298.257223563;
inline constexpr double kE2 = kF * (2.0 - kF);
inline constexpr double kRad = std::numbers::pi / 180.0;

struct Llh {
  double lat_deg, lon_deg, h_m;
};

inline Vec3 ecef_of(const Llh& g) {
  const double lat = g.lat_deg * kRad, lon = g.lon_deg * kRad;
  const double nu = kA / std::sqrt(1.0 - kE2 * std::sin(lat) * std::sin(lat));
  return {(nu + g.h_m) * std::cos(lat) * std::cos(lon),
          (nu + g.h_m) * std::cos(lat) * std::sin(lon), (nu * (1.0 - kE2) + g.h_m) * std::sin(lat)};
}

// Fixed-point iteration lat = atan(z / (rho (1 - e2 nu / (nu + h)))) to convergence.
inline Llh llh_of(const Vec3& p) {
  const double rho = std::hypot(p[0], p[1]);
  double lat = std::atan2(p[2], rho * (1.0 - kE2)), h = 0;
  for (int k = 0; k < 60; ++k) {
    const double nu = kA / std::sqrt(1.0 - kE2 * std::sin(lat) * std::sin(lat));
    h = rho / std::cos(lat) - nu;
    lat = std::atan2(p[2], rho * (1.0 - kE2 * nu / (nu + h)));
  }
  return {lat / kRad, std::atan2(p[1], p[0]) / kRad, h};
}

// Ellipsoidal orthographic projection about (lat0, lon0) (PROJ's ortho formulas).
inline std::array<double, 2> ortho(double lat0_deg, double lon0_deg, double lat_deg,
                                   double lon_deg) {
  const double p0 = lat0_deg * kRad, p = lat_deg * kRad, dl = (lon_deg - lon0_deg) * kRad;
  const double nu = kA / std::sqrt(1.0 - kE2 * std::sin(p) * std::sin(p));
  const double nu0 = kA / std::sqrt(1.0 - kE2 * std::sin(p0) * std::sin(p0));
  const double x = nu * std::cos(p) * std::sin(dl);
  const double y = nu * (std::sin(p) * std::cos(p0) - std::cos(p) * std::sin(p0) * std::cos(dl)) +
                   kE2 * (nu0 * std::sin(p0) - nu * std::sin(p)) * std::cos(p0);
  return {x, y};
}

// Inverse of ortho by Newton's method on (lat, lon) with a numerical Jacobian.
inline std::array<double, 2> ortho_inverse(double lat0_deg, double lon0_deg, double x, double y) {
  double lat = lat0_deg + y / 111000.0, lon = lon0_deg + x / (111000.0 * std::cos(lat0_deg * kRad));
  for (int it = 0; it < 20; ++it) {
    const auto f = ortho(lat0_deg, lon0_deg, lat, lon);
    const double d = 1e-7;
    const auto fa = ortho(lat0_deg, lon0_deg, lat + d, lon);
    const auto fo = ortho(lat0_deg, lon0_deg, lat, lon + d);
    const double j11 = (fo[0] - f[0]) / d, j12 = (fa[0] - f[0]) / d;  // dx/dlon, dx/dlat
    const double j21 = (fo[1] - f[1]) / d, j22 = (fa[1] - f[1]) / d;
    const double rx = x - f[0], ry = y - f[1];
    const double det = j11 * j22 - j12 * j21;
    lon += (rx * j22 - ry * j12) / det;
    lat += (j11 * ry - j21 * rx) / det;
  }
  return {lat, lon};
}

inline std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("brdf_site_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// A site whose heights are height(x, y) at the cell centres (grid coordinates), flat normals
// (up), sky view 1, material (i + j) % names, horizons 0.
inline SiteContent analytic_site(const SiteGrid& grid,
                                 const std::function<double(double, double)>& height,
                                 std::vector<std::string> names = {"paint", "aluminium",
                                                                   "nickel"}) {
  SiteContent c;
  c.grid = grid;
  const std::size_t n = grid.cells();
  c.height_m.resize(n);
  c.normal_enu.resize(3 * n);
  c.sky_view.assign(n, 1.0f);
  c.material.resize(n);
  c.horizon_deg.assign(n * grid.sectors, 0.0f);
  for (std::uint32_t j = 0; j < grid.ny; ++j)
    for (std::uint32_t i = 0; i < grid.nx; ++i) {
      const std::size_t k = std::size_t{j} * grid.nx + i;
      c.height_m[k] =
          static_cast<float>(height(grid.x0_m + i * grid.cell_m, grid.y0_m + j * grid.cell_m));
      c.normal_enu[3 * k + 2] = 1.0f;
      c.material[k] = static_cast<std::uint8_t>((i + j) % names.size());
    }
  c.material_names = std::move(names);
  c.provenance = "test site";
  c.classes_text = "code,material\n";
  return c;
}

}  // namespace brdf::site::test
