#pragma once
// Table axes and interpolation stencils. Standard library only.
//
// An axis has n >= 2 nodes, uniformly spaced in a mapped coordinate u(x): x_j = x(u_lo + j du),
// du = (u(hi) - u(lo)) / (n - 1). Mappings: linear (u = x) and asinh (u = asinh(x / c), nodes
// spaced ~c du near x = 0 and growing geometrically away from it: the place for a narrow
// specular lobe centred at x = 0). Interpolation
// along an axis is 4-point Lagrange (cubic; reproduces cubic polynomials exactly, error
// (h^4 / 24) max|f''''| * max|(t+1) t (t-1) (t-2)| <= (9/16)(h^4 / 24) max|f''''| on an inner
// cell), with the stencil shifted inward at the first and last cell so that it never reads
// outside the table (one-sided there, same order). Axes with 2 or 3 nodes use linear or
// quadratic Lagrange over all their nodes. At a node the weights are exactly (0, 1, 0, 0): node
// values come back bit-exact.
//
// Out-of-range policy (one, everywhere): a coordinate outside [lo, hi] by more than
// kAxisTolerance of the axis span is "outside", reported to the caller (who flags the pixel);
// the stencil is then computed at the clamped coordinate so outputs stay finite. Within the
// tolerance (rounding noise of the geometry), the coordinate is clamped silently.
#include <array>
#include <cstdint>

namespace brdf::rt {

inline constexpr double kAxisTolerance = 1e-9;

enum class AxisMapping : std::uint32_t { kLinear = 0, kAsinh = 1 };

struct Axis {
  double lo = 0, hi = 1;
  std::uint32_t n = 2;
  AxisMapping mapping = AxisMapping::kLinear;
  double scale = 1;  // c of the asinh mapping (> 0)

  double to_u(double x) const;
  double from_u(double u) const;
  double node(std::uint32_t j) const;
  bool valid() const;  // finite, lo < hi, 2 <= n <= 65536, scale > 0
};

struct Stencil {
  std::uint32_t first = 0;  // index of the first node used
  std::uint32_t count = 0;  // 2, 3 or 4
  std::array<double, 4> w{};
  bool outside = false;  // coordinate was outside the axis (beyond tolerance)
};

// Lagrange weights for x on `axis` (see policy above). NaN is "outside" (at lo).
Stencil axis_stencil(const Axis& axis, double x);

// An axis with its mapped end points computed once (the kernel keeps one per table axis, so a
// stencil costs one mapping of x, not three). axis_stencil(AxisFrame(a), x) is bit-identical
// to axis_stencil(a, x).
struct AxisFrame {
  Axis axis;
  double u_lo = 0, u_hi = 1;
  AxisFrame() = default;
  explicit AxisFrame(const Axis& a) : axis(a), u_lo(a.to_u(a.lo)), u_hi(a.to_u(a.hi)) {}
};
Stencil axis_stencil(const AxisFrame& frame, double x);

}  // namespace brdf::rt
