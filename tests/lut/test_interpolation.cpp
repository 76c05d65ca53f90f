// Axes and 4-point Lagrange stencils (lut/runtime/interpolation.h): exact nodes, exact cubics,
// one-sided stencils at the edges, the out-of-range policy.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "lut/runtime/interpolation.h"

namespace brdf::rt {
namespace {

double interpolate(const Axis& a, const std::function<double(double)>& f, double x) {
  const Stencil s = axis_stencil(a, x);
  double v = 0;
  for (std::uint32_t j = 0; j < s.count; ++j) v += s.w[j] * f(a.node(s.first + j));
  return v;
}

TEST(Interpolation, NodesComeBackBitExact) {
  const Axis a{-0.3, 1.7, 9};
  for (std::uint32_t j = 0; j < a.n; ++j) {
    const Stencil s = axis_stencil(a, a.node(j));
    ASSERT_FALSE(s.outside);
    // The stencil includes node j with weight exactly 1 and the others exactly 0.
    for (std::uint32_t k = 0; k < s.count; ++k)
      EXPECT_EQ(s.w[k], (s.first + k == j) ? 1.0 : 0.0) << "node " << j;
  }
}

// Identity: 4-point Lagrange reproduces every cubic exactly, including on the first and last
// cells where the stencil is one-sided. Tolerance: 1e-13 relative (rounding only).
TEST(Interpolation, CubicsAreExactEverywhereIncludingEdges) {
  const Axis a{0.1, 0.9, 6};
  auto cubic = [](double x) { return 2.0 - 3.0 * x + 0.5 * x * x + 4.0 * x * x * x; };
  for (double x = 0.1; x <= 0.9; x += 0.0137)
    EXPECT_NEAR(interpolate(a, cubic, x), cubic(x), 1e-13 * 4) << x;
  EXPECT_NEAR(interpolate(a, cubic, 0.9), cubic(0.9), 1e-13);
}

TEST(Interpolation, ShortAxesUseAllTheirNodes) {
  const Axis two{0, 1, 2}, three{0, 1, 3};
  auto line = [](double x) { return 3 * x - 1; };
  auto quad = [](double x) { return x * x - x + 2; };
  EXPECT_NEAR(interpolate(two, line, 0.3), line(0.3), 1e-15);
  EXPECT_NEAR(interpolate(three, quad, 0.7), quad(0.7), 1e-14);
  EXPECT_EQ(axis_stencil(two, 0.3).count, 2u);
  EXPECT_EQ(axis_stencil(three, 0.3).count, 3u);
}

// Error bound of interpolation.h for a smooth function: (9/16)(h^4/24) max|f''''| on inner
// cells; for sin on [0, 1] with 11 nodes, h = 0.1, |f''''| <= 1: 2.3e-6. One-sided end cells
// have a larger constant (|u(u-1)(u-2)(u-3)| <= 1 on [0, 1] -> h^4/24 = 4.2e-6).
TEST(Interpolation, SmoothFunctionErrorWithinTheStatedBound) {
  const Axis a{0, 1, 11};
  auto f = [](double x) { return std::sin(x); };
  double worst_inner = 0, worst_edge = 0;
  for (double x = 0; x <= 1.0; x += 0.001) {
    const double e = std::abs(interpolate(a, f, x) - f(x));
    (x < 0.1 || x > 0.9 ? worst_edge : worst_inner) =
        std::max(x < 0.1 || x > 0.9 ? worst_edge : worst_inner, e);
  }
  EXPECT_LT(worst_inner, 0.5625 * 1e-4 / 24.0);
  EXPECT_LT(worst_edge, 1e-4 / 24.0);
}

// asinh mapping: nodes uniform in u = asinh(x / c), so a cubic in u is reproduced exactly;
// node spacing near 0 is c du and grows away from it.
TEST(Interpolation, AsinhAxisIsExactForCubicsInTheMappedCoordinate) {
  const Axis a{-0.2, 1.4, 21, AxisMapping::kAsinh, 0.05};
  ASSERT_TRUE(a.valid());
  EXPECT_EQ(a.node(0), -0.2);
  EXPECT_EQ(a.node(20), 1.4);
  double spacing_near_zero = 1e9, spacing_far = 0;
  for (std::uint32_t j = 1; j < a.n; ++j) {
    const double h = a.node(j) - a.node(j - 1);
    EXPECT_GT(h, 0);
    if (std::abs(a.node(j)) < 0.05) spacing_near_zero = std::min(spacing_near_zero, h);
    spacing_far = std::max(spacing_far, h);
  }
  EXPECT_GT(spacing_far, 5 * spacing_near_zero);
  auto f = [&](double x) {
    const double u = std::asinh(x / 0.05);
    return 1 + u - 0.3 * u * u + 0.01 * u * u * u;
  };
  for (double x = -0.2; x <= 1.4; x += 0.00913) EXPECT_NEAR(interpolate(a, f, x), f(x), 1e-12) << x;
  Axis bad = a;
  bad.scale = 0;
  EXPECT_FALSE(bad.valid());
}

TEST(Interpolation, OutsideIsFlaggedAndClamped) {
  const Axis a{0, 1, 5};
  Stencil s = axis_stencil(a, 1.0 + 1e-12);  // rounding noise: inside, clamped
  EXPECT_FALSE(s.outside);
  s = axis_stencil(a, 1.001);
  EXPECT_TRUE(s.outside);
  // Evaluated at the clamped coordinate (the last node).
  EXPECT_EQ(s.first + 3, 4u);
  EXPECT_EQ(s.w[3], 1.0);
  s = axis_stencil(a, -0.5);
  EXPECT_TRUE(s.outside);
  EXPECT_EQ(s.first, 0u);
  EXPECT_EQ(s.w[0], 1.0);
  s = axis_stencil(a, std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(s.outside);
  EXPECT_EQ(s.w[0], 1.0);
}

}  // namespace
}  // namespace brdf::rt
