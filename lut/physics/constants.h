#pragma once
// Physical constants (SI 2019 exact values) and solar geometry defaults.
namespace brdf::phys {

inline constexpr double kPi = 3.14159265358979323846264338327950288;
inline constexpr double kTwoPi = 2.0 * kPi;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

// SI 2019 defining constants (exact).
inline constexpr double kPlanck_J_s = 6.62607015e-34;     // h
inline constexpr double kSpeedOfLight_m_s = 299792458.0;  // c
inline constexpr double kBoltzmann_J_K = 1.380649e-23;    // k

// Mean solar radius (IAU 2015 nominal) and mean Earth-Sun distance (1 au, IAU 2012 exact).
inline constexpr double kSunRadius_m = 6.957e8;
inline constexpr double kSunDistance_m = 1.495978707e11;

}  // namespace brdf::phys
