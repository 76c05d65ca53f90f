#include "lut/runtime/interpolation.h"

#include <cmath>

namespace brdf::rt {

double Axis::to_u(double x) const {
  return mapping == AxisMapping::kAsinh ? std::asinh(x / scale) : x;
}

double Axis::from_u(double u) const {
  return mapping == AxisMapping::kAsinh ? scale * std::sinh(u) : u;
}

double Axis::node(std::uint32_t j) const {
  if (j == 0) return lo;
  if (j + 1 == n) return hi;
  const double ulo = to_u(lo), uhi = to_u(hi);
  return from_u(ulo + (uhi - ulo) * static_cast<double>(j) / (n - 1));
}

bool Axis::valid() const {
  const bool map_ok = mapping == AxisMapping::kLinear ||
                      (mapping == AxisMapping::kAsinh && std::isfinite(scale) && scale > 0);
  return std::isfinite(lo) && std::isfinite(hi) && lo < hi && n >= 2 && n <= 65536 && map_ok;
}

Stencil axis_stencil(const Axis& axis, double x) { return axis_stencil(AxisFrame(axis), x); }

Stencil axis_stencil(const AxisFrame& frame, double x) {
  const Axis& axis = frame.axis;
  Stencil s;
  const double span = axis.hi - axis.lo;
  const double tol = kAxisTolerance * span;
  if (!(x >= axis.lo - tol && x <= axis.hi + tol)) s.outside = true;  // NaN lands here too
  const double ulo = frame.u_lo, uhi = frame.u_hi;
  double t = (axis.to_u(x) - ulo) / (uhi - ulo) * static_cast<double>(axis.n - 1);
  // Guard: clamp into the table (NaN -> 0) so that the stencil is always readable.
  if (!(t > 0)) t = 0;
  const double t_max = static_cast<double>(axis.n - 1);
  if (t > t_max) t = t_max;

  s.count = axis.n >= 4 ? 4 : axis.n;
  // Cell index, then the stencil's first node: one node before the cell, shifted inward at
  // the ends.
  const auto cell = static_cast<std::int64_t>(std::floor(t));
  std::int64_t first = (s.count == 4) ? cell - 1 : 0;
  const std::int64_t last_first = static_cast<std::int64_t>(axis.n) - s.count;
  if (first < 0) first = 0;
  if (first > last_first) first = last_first;
  s.first = static_cast<std::uint32_t>(first);
  const double u = t - static_cast<double>(first);  // position within the stencil, in nodes
  switch (s.count) {
    case 2: s.w = {1.0 - u, u, 0.0, 0.0}; break;
    case 3: s.w = {0.5 * (u - 1.0) * (u - 2.0), -u * (u - 2.0), 0.5 * u * (u - 1.0), 0.0}; break;
    default: {
      // Multiplications by 1/6 and 1/2, not divisions (two divisions per stencil were a third of
      // its time): within an ulp of the quotients, and at a node (u integer) every product but
      // one has a zero factor, so the weights are still exactly (0, 1, 0, 0) there.
      constexpr double kSixth = 1.0 / 6.0;
      const double a = u, b = u - 1.0, c = u - 2.0, d = u - 3.0;
      s.w = {-(b * c * d) * kSixth, (a * c * d) * 0.5, -(a * b * d) * 0.5, (a * b * c) * kSixth};
    }
  }
  return s;
}

}  // namespace brdf::rt
