#pragma once
// Residual plots of a fit, as PNG (OpenCV): the in-plane BRDF against the signed scattering
// angle on a logarithmic BRDF axis, data (dots with 1-sigma bars) and model (line), one panel
// per incident angle, like the seed's Figures 38-51; under each panel a strip with the relative
// residual (f_meas - f_fit) / f_meas of eq 157, clipped to [-1, 1].
//
// Conventions: signed theta_s, forward side (phi_s = 180 deg, the specular side) positive,
// backscatter side (phi_s = 0) negative, as in the seed's plots; rows out of the plane of
// incidence are not drawn (they still count in the fit).
#include <string>
#include <vector>

#include "lut/fit/measurements.h"
#include "lut/physics/model.h"

namespace brdf::fit {

struct PlotOptions {
  int panel_width_px = 460;
  int panel_height_px = 330;
  int residual_height_px = 90;
  int columns = 2;  // panels per row
};

// Writes one PNG for the data at `wavelength_um`. Throws InputError when the file cannot
// be written or no in-plane data exist at that wavelength. Returns the number of panels.
int plot_in_plane_fit(const std::vector<Measurement>& data, const phys::BrdfModel& model,
                      double wavelength_um, const std::string& path, const std::string& title,
                      const PlotOptions& options = {});

// One PNG per data wavelength, "<prefix>_<lambda>um.png" (lambda with up to 4 decimals,
// '.' kept). Returns the paths written.
std::vector<std::string> plot_fit_by_wavelength(const std::vector<Measurement>& data,
                                                const phys::BrdfModel& model,
                                                const std::string& prefix, const std::string& title,
                                                const PlotOptions& options = {});

}  // namespace brdf::fit
