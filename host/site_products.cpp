#include "host/site_products.h"

#include <limits>

namespace brdf::host {

namespace {

fw::SensorModelConfig flat(fw::SensorModelConfig c) {
  c.slope_deg = 0;
  c.aspect_deg = 0;
  return c;
}

RasterSpec product_spec(const std::string& path, std::size_t samples, std::size_t lines,
                        std::size_t bands, EnviDataType type, std::string description,
                        std::vector<std::string> names) {
  RasterSpec s;
  s.path = path;
  s.format = RasterFormat::kEnvi;
  s.interleave = Interleave::kBip;
  s.samples = samples;
  s.lines = lines;
  s.bands = bands;
  s.type = type;
  s.description = std::move(description);
  s.band_names = std::move(names);
  return s;
}

}  // namespace

SiteLineGeoref::SiteLineGeoref(const site::SiteReader& site, const fw::SensorModelConfig& sensor,
                               const std::vector<std::string>& table_materials,
                               const std::string& table_source)
    : flat_(flat(sensor)),
      geometry_(site, table_materials, table_source, flat_.pixels()),
      line_(geometry_.make_line()) {
  ws_.resize(3 * std::size_t{flat_.pixels()});
}

void SiteLineGeoref::line(const LineNav& nav, std::vector<site::GroundHit>& out) const {
  flat_.view_vectors({nav.roll_deg, nav.pitch_deg, nav.yaw_deg}, ws_.data());
  // The sun does not enter the ground points: the zenith stands in for it.
  const double sun_enu[3] = {0.0, 0.0, 1.0};
  line::SiteCounts counts;
  geometry_.georeference({nav.lat_deg, nav.lon_deg, nav.height_m}, ws_.data(), sun_enu, line_,
                         counts);
  out.assign(line_.hits.begin(), line_.hits.end());
}

std::uint8_t SiteLineGeoref::table_material(const site::GroundHit& hit) const {
  const std::uint32_t m = geometry_.table_material(hit);
  return m == rt::kNoMaterial ? site::kMaterialNone : static_cast<std::uint8_t>(m);
}

SiteProducts::SiteProducts(const std::string& prefix, std::size_t samples, std::size_t lines)
    : igm_(product_spec(prefix + "_igm.bip", samples, lines, 3, EnviDataType::kF64,
                        "ground point of each pixel (WGS-84, ellipsoidal height; NaN off site)",
                        {"lat_deg", "lon_deg", "height_m"})),
      material_(product_spec(prefix + "_material.bip", samples, lines, 1, EnviDataType::kU8,
                             "material index of each pixel in the correction table (255 none)",
                             {"material"})),
      igm_line_(3 * samples),
      material_line_(samples) {}

void SiteProducts::write_line(std::size_t line, const std::vector<site::GroundHit>& hits,
                              const SiteLineGeoref& georef) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t p = 0; p < material_line_.size(); ++p) {
    const bool hit = p < hits.size() && hits[p].status == site::HitStatus::kHit;
    igm_line_[3 * p] = hit ? hits[p].geodetic.lat_deg : nan;
    igm_line_[3 * p + 1] = hit ? hits[p].geodetic.lon_deg : nan;
    igm_line_[3 * p + 2] = hit ? hits[p].geodetic.height_m : nan;
    material_line_[p] = p < hits.size() ? georef.table_material(hits[p]) : site::kMaterialNone;
  }
  igm_.write_lines<double>(line, 1, igm_line_);
  material_.write_lines<std::uint8_t>(line, 1, material_line_);
}

void SiteProducts::close() {
  igm_.close();
  material_.close();
}

}  // namespace brdf::host
