#pragma once
// The coherent glint (issue 22 decision 4; docs/physics.md "The reflected sun's disc"): the
// coherent part of the MBK family, exp(-g_s(theta_i)) F(theta_i) delta(w_s - mirror(w_i)),
// reflects the sun's disc itself. A pixel whose cone overlaps the sun's mirror image sees
//   L_coh,b = C_b(theta_i) L_sun,b x Omega_overlap / Omega_pixel,   C_b = exp(-g_s) F_b,
// at the sensor tau_b L_coh,b: hundreds of times the saturation radiance wherever the overlap is
// not tiny, so the kernel treats it as a mask (kFlagCoherentGlint; bands whose predicted signal
// reaches saturation are saturated). These are the geometric parts, written once for the
// kernel, the baker's check and the host's double-precision reference. Standard library only.
//
// Small-angle approximation: the pixel's cone (half-angle ifov/2 around w_s: the IFOV's square
// taken as its inscribed circle) and the sun's mirror image (a disc of angular radius
// r_sun + margin around mirror(w_i)) are discs in the tangent plane, their solid angles the
// areas pi r^2 (relative error ~ r^2 / 12: 2e-6 for the sun's 4.7 mrad), their overlap the
// planar two-circle lens. The margin widens the image for the facet normal's uncertainty (a
// normal tilted by delta turns the mirror direction by 2 delta), so the prediction is an upper
// bound on the signal wherever the true normal lies within the margin.
namespace brdf::rt {

// The sun's apparent angular radius (mean Earth-Sun distance: 0.2666 deg).
inline constexpr double kSunAngularRadiusRad = 0.2666 * 3.14159265358979323846 / 180.0;

// The angle (rad) between w_s and the mirror image of w_i about the facet normal, in the frame
// where the sun's azimuth is 0: mirror(w_i) = (-sin theta_i, 0, cos theta_i), w_s = (v_x, v_y,
// cos theta_s), so cos(angle) = cos theta_i cos theta_s - sin theta_i v_x. Computed as
// 2 atan2(|w_s - m|, |w_s + m|), accurate at and near 0 where acos of the dot product would lose
// half the digits (at 1e-4 rad, acos is off by ~1e-8 rad relative 1e-4).
double mirror_angle_rad(double cos_theta_i, double sin_theta_i, double cos_theta_s, double v_x,
                        double v_y);

// Area of the intersection of two discs of radii r1, r2 >= 0 whose centres are d >= 0 apart
// (the lens of two circles): 0 for d >= r1 + r2, pi min(r1, r2)^2 for d <= |r1 - r2|, else
//   r1^2 acos(c1) + r2^2 acos(c2) - sqrt((-d + r1 + r2)(d + r1 - r2)(d - r1 + r2)(d + r1 + r2)) / 2
// with c1 = (d^2 + r1^2 - r2^2) / (2 d r1), c2 = (d^2 + r2^2 - r1^2) / (2 d r2) (clamped to
// [-1, 1] against rounding). In the small-angle approximation, with angles in rad, it is the
// overlap solid angle (sr) of two cones. NaN in, 0 out (no overlap claimed).
double disc_overlap_area(double r1, double r2, double d);

// The share of the pixel's cone (half-angle pixel_radius_rad > 0) that the sun's mirror image
// (radius image_radius_rad) covers, whose centre is mirror_angle_rad from the pixel's axis:
// disc_overlap_area / (pi pixel_radius^2), in [0, 1]; 0 for a non-positive pixel radius.
double coherent_glint_fraction(double mirror_angle_rad, double pixel_radius_rad,
                               double image_radius_rad);

}  // namespace brdf::rt
