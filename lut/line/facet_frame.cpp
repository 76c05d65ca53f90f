#include "lut/line/facet_frame.h"

#include <cmath>

namespace brdf::line {

FacetFrame FacetFrame::from_normal_enu(const double n_enu[3]) {
  FacetFrame f;
  const double len = std::hypot(n_enu[0], n_enu[1], n_enu[2]);
  for (int k = 0; k < 3; ++k) f.z[k] = n_enu[k] / len;
  double x[3] = {1.0 - f.z[0] * f.z[0], -f.z[0] * f.z[1], -f.z[0] * f.z[2]};
  double lx = std::hypot(x[0], x[1], x[2]);
  // Guard: a vertical facet facing east or west (east is the normal itself).
  if (lx < 1e-9) {
    x[0] = 0;
    x[1] = 1;
    x[2] = 0;
    lx = 1;
  }
  for (int k = 0; k < 3; ++k) f.x[k] = x[k] / lx;
  f.y[0] = f.z[1] * f.x[2] - f.z[2] * f.x[1];
  f.y[1] = f.z[2] * f.x[0] - f.z[0] * f.x[2];
  f.y[2] = f.z[0] * f.x[1] - f.z[1] * f.x[0];
  return f;
}

void FacetFrame::to_surface(const double e[3], double out[3]) const {
  out[0] = x[0] * e[0] + x[1] * e[1] + x[2] * e[2];
  out[1] = y[0] * e[0] + y[1] * e[1] + y[2] * e[2];
  out[2] = z[0] * e[0] + z[1] * e[1] + z[2] * e[2];
}

}  // namespace brdf::line
