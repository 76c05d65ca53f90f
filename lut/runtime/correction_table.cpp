#include "lut/runtime/correction_table.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "lut/format/bytes.h"

namespace brdf::rt {

namespace {

using lut::ByteReader;
using lut::ByteWriter;
using lut::ElementType;
using lut::FormatError;

std::string mat_tag(std::size_t m, const char* suffix) {
  return "MAT." + std::to_string(m) + suffix;
}

void put_axis(ByteWriter& w, const Axis& a) {
  w.put(a.lo);
  w.put(a.hi);
  w.put(a.n);
  w.put(static_cast<std::uint32_t>(a.mapping));
  w.put(a.scale);
}

Axis get_axis(ByteReader& r) {
  Axis a;
  a.lo = r.get<double>("axis lo");
  a.hi = r.get<double>("axis hi");
  a.n = r.get<std::uint32_t>("axis n");
  const auto map = r.get<std::uint32_t>("axis mapping");
  if (map > 1)
    throw FormatError("section '" + r.section() + "': unknown axis mapping " + std::to_string(map));
  a.mapping = static_cast<AxisMapping>(map);
  a.scale = r.get<double>("axis scale");
  return a;
}

void add_scaled(lut::FileWriter& w, const std::string& tag, const ScaledColumns& s) {
  const auto words = s.serialize();
  w.add_array<std::int32_t>(tag, words);
}

ScaledColumns get_scaled(const lut::LutFile& f, const std::string& tag) {
  return ScaledColumns::parse(f.array<std::int32_t>(tag), f.source() + ": section '" + tag + "'");
}

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw FormatError(source + ": " + what);
}

void check_scaled(const ScaledColumns& s, std::uint32_t rows, std::uint32_t cols,
                  const std::string& source, const std::string& what) {
  if (s.rows != rows || s.cols != cols || s.raw.size() != std::size_t{rows} * cols ||
      s.frac_bits.size() != cols)
    fail(source, what + " is " + std::to_string(s.rows) + " x " + std::to_string(s.cols) +
                     ", expected " + std::to_string(rows) + " x " + std::to_string(cols));
}

bool any_coherent(const CorrectionTable& t) {
  return std::any_of(t.materials.begin(), t.materials.end(),
                     [](const MaterialTable& m) { return m.has_coherent(); });
}

}  // namespace

float bt_node_radiance(const BrightnessTable& bt, std::uint32_t band, std::uint32_t j) {
  return std::bit_cast<float>((bt.first[band] + j) << bt.segment_shift);
}

void bt_node_range(float lo, float hi, std::uint32_t shift, std::uint32_t* first,
                   std::uint32_t* count) {
  const std::uint32_t lo_bits = std::bit_cast<std::uint32_t>(lo);
  const std::uint32_t hi_bits = std::bit_cast<std::uint32_t>(hi);
  const std::uint32_t f = lo_bits >> shift;
  std::uint32_t last = hi_bits >> shift;
  if ((hi_bits & ((1u << shift) - 1u)) != 0) ++last;
  *first = f;
  *count = std::max<std::uint32_t>(last - f + 1, 2);
}

namespace {

// A brightness table as three sections TAG.META (t_lo, t_hi, segment shift), TAG.INDEX (first,
// count, offset per band) and TAG.VALUES; the plain table keeps its 1.x layout (META, BT.*).
void add_brightness(lut::FileWriter& w, const std::string& tag, const BrightnessTable& bt) {
  ByteWriter meta;
  meta.put(bt.t_lo_K);
  meta.put(bt.t_hi_K);
  meta.put(bt.segment_shift);
  w.add(tag + ".META", ElementType::kBytes, meta.take());
  std::vector<std::uint32_t> index = bt.first;
  index.insert(index.end(), bt.count.begin(), bt.count.end());
  index.insert(index.end(), bt.offset.begin(), bt.offset.end());
  w.add_array<std::uint32_t>(tag + ".INDEX", index);
  w.add_array<std::uint32_t>(tag + ".VALUES", bt.values);
}

BrightnessTable get_brightness(const lut::LutFile& f, const std::string& tag,
                               std::uint32_t n_bands) {
  BrightnessTable bt;
  ByteReader meta = f.reader(tag + ".META");
  bt.t_lo_K = meta.get<double>("t_lo");
  bt.t_hi_K = meta.get<double>("t_hi");
  bt.segment_shift = meta.get<std::uint32_t>("segment shift");
  meta.expect_end();
  const auto index = f.array<std::uint32_t>(tag + ".INDEX");
  if (index.size() != 3 * std::size_t{n_bands})
    fail(f.source(), "section '" + tag + ".INDEX' has " + std::to_string(index.size()) +
                         " values, expected " + std::to_string(3 * n_bands));
  bt.first.assign(index.begin(), index.begin() + n_bands);
  bt.count.assign(index.begin() + n_bands, index.begin() + 2 * n_bands);
  bt.offset.assign(index.begin() + 2 * n_bands, index.end());
  bt.values = f.array<std::uint32_t>(tag + ".VALUES");
  if (bt.values.empty()) fail(f.source(), "section '" + tag + ".VALUES' is empty");
  return bt;
}

void check_brightness(const BrightnessTable& bt, std::uint32_t nb, const std::string& src,
                      const std::string& what) {
  if (bt.segment_shift < 8 || bt.segment_shift > 23)
    fail(src, what + " segment shift out of range");
  if (bt.first.size() != nb || bt.count.size() != nb || bt.offset.size() != nb)
    fail(src, what + " index size mismatch");
  for (std::uint32_t b = 0; b < nb; ++b) {
    const std::uint64_t end = std::uint64_t{bt.offset[b]} + bt.count[b];
    if (bt.count[b] < 2 || end > bt.values.size())
      fail(src, what + " of band " + std::to_string(b) + " out of bounds");
    // Nodes must be positive finite float32 radiances: first << shift >= smallest normal,
    // (first + count - 1) << shift below the infinity bit pattern.
    const std::uint64_t lo_bits = std::uint64_t{bt.first[b]} << bt.segment_shift;
    const std::uint64_t hi_bits = (std::uint64_t{bt.first[b]} + bt.count[b] - 1)
                                  << bt.segment_shift;
    if (lo_bits < 0x00800000u || hi_bits >= 0x7F800000u)
      fail(src, what + " of band " + std::to_string(b) + " has non-normal node radiances");
    for (std::uint32_t j = 1; j < bt.count[b]; ++j)
      if (!(bt.values[bt.offset[b] + j] > bt.values[bt.offset[b] + j - 1]))
        fail(src, what + " of band " + std::to_string(b) + " is not increasing at node " +
                      std::to_string(j));
  }
}

}  // namespace

SlopeBox slope_box(double theta_i_lo, double theta_i_hi, double theta_s_hi) {
  // Half-angle forms: in-plane p = tan((theta_i +- theta_s) / 2); q is largest across the
  // plane at the largest angles.
  return {std::tan(0.5 * (theta_i_lo - theta_s_hi)), std::tan(0.5 * (theta_i_hi + theta_s_hi)),
          std::sin(theta_s_hi) / (std::cos(theta_i_hi) + std::cos(theta_s_hi))};
}

lut::FileWriter table_writer(const CorrectionTable& t) {
  validate_table(t, "table");
  lut::FileWriter w;
  ByteWriter meta;
  meta.put(t.bands());
  meta.put(static_cast<std::uint32_t>(t.materials.size()));
  meta.put(t.theta_i_lo);
  meta.put(t.theta_i_hi);
  meta.put(t.theta_s_lo);
  meta.put(t.theta_s_hi);
  meta.put(t.glint_threshold);
  meta.put(t.bt.t_lo_K);
  meta.put(t.bt.t_hi_K);
  meta.put(t.bt.segment_shift);
  w.add("META", ElementType::kBytes, meta.take());

  std::vector<double> bands = t.center_um;
  bands.insert(bands.end(), t.fwhm_um.begin(), t.fwhm_um.end());
  w.add_array<double>("BANDS", bands);
  add_scaled(w, "ATMOS", t.atmosphere);

  std::vector<std::uint32_t> index = t.bt.first;
  index.insert(index.end(), t.bt.count.begin(), t.bt.count.end());
  index.insert(index.end(), t.bt.offset.begin(), t.bt.offset.end());
  w.add_array<std::uint32_t>("BT.INDEX", index);
  w.add_array<std::uint32_t>("BT.VALUES", t.bt.values);
  if (t.has_emission_bt()) add_brightness(w, "EBT", t.emission_bt);

  for (std::size_t m = 0; m < t.materials.size(); ++m) {
    const MaterialTable& mt = t.materials[m];
    ByteWriter h;
    h.put_string(mt.name);
    h.put(static_cast<std::uint32_t>(mt.solar));
    h.put(static_cast<std::uint32_t>(mt.emissivity));
    put_axis(h, mt.axis_theta_i);
    put_axis(h, mt.axis_p);
    put_axis(h, mt.axis_q);
    put_axis(h, mt.axis_theta_s);
    h.put(mt.floor_radiance);
    w.add(mat_tag(m, ""), ElementType::kBytes, h.take());
    if (mt.solar == SolarKind::kLambertian) add_scaled(w, mat_tag(m, ".LAMB"), mt.lambertian);
    if (mt.solar == SolarKind::kTable) {
      add_scaled(w, mat_tag(m, ".BASIS"), mt.basis);
      add_scaled(w, mat_tag(m, ".WEIGHTS"), mt.weights);
      add_scaled(w, mat_tag(m, ".OFFSET"), mt.offset);
    }
    add_scaled(w, mat_tag(m, ".EPS"), mt.eps);
    if (mt.has_coherent()) {
      ByteWriter c;
      put_axis(c, mt.axis_coherent);
      w.add(mat_tag(m, ".COH"), ElementType::kBytes, c.take());
      add_scaled(w, mat_tag(m, ".COH.C"), mt.coherent);
    }
  }
  if (any_coherent(t)) {
    ByteWriter c;
    c.put(t.coherent.ifov_rad);
    c.put(t.coherent.sun_radius_rad);
    c.put(t.coherent.normal_margin_rad);
    w.add("COHERENT", ElementType::kBytes, c.take());
    add_scaled(w, "COHERENT.SUN", t.coherent.sun_at_sensor);
  }
  return w;
}

CorrectionTable load_table(const lut::LutFile& f) {
  CorrectionTable t;
  ByteReader meta = f.reader("META");
  const auto n_bands = meta.get<std::uint32_t>("band count");
  const auto n_mat = meta.get<std::uint32_t>("material count");
  if (n_bands == 0 || n_bands > kMaxBands)
    fail(f.source(),
         "band count " + std::to_string(n_bands) + " outside 1.." + std::to_string(kMaxBands));
  if (n_mat == 0 || n_mat > kMaxMaterials)
    fail(f.source(), "material count " + std::to_string(n_mat) + " outside 1.." +
                         std::to_string(kMaxMaterials));
  t.theta_i_lo = meta.get<double>("theta_i_lo");
  t.theta_i_hi = meta.get<double>("theta_i_hi");
  t.theta_s_lo = meta.get<double>("theta_s_lo");
  t.theta_s_hi = meta.get<double>("theta_s_hi");
  t.glint_threshold = meta.get<double>("glint_threshold");
  t.bt.t_lo_K = meta.get<double>("bt t_lo");
  t.bt.t_hi_K = meta.get<double>("bt t_hi");
  t.bt.segment_shift = meta.get<std::uint32_t>("bt segment shift");
  meta.expect_end();

  const auto bands = f.array<double>("BANDS");
  if (bands.size() != 2 * std::size_t{n_bands})
    fail(f.source(), "section 'BANDS' has " + std::to_string(bands.size()) + " values, expected " +
                         std::to_string(2 * n_bands));
  t.center_um.assign(bands.begin(), bands.begin() + n_bands);
  t.fwhm_um.assign(bands.begin() + n_bands, bands.end());
  t.atmosphere = get_scaled(f, "ATMOS");

  const auto index = f.array<std::uint32_t>("BT.INDEX");
  if (index.size() != 3 * std::size_t{n_bands})
    fail(f.source(), "section 'BT.INDEX' has " + std::to_string(index.size()) +
                         " values, expected " + std::to_string(3 * n_bands));
  t.bt.first.assign(index.begin(), index.begin() + n_bands);
  t.bt.count.assign(index.begin() + n_bands, index.begin() + 2 * n_bands);
  t.bt.offset.assign(index.begin() + 2 * n_bands, index.end());
  t.bt.values = f.array<std::uint32_t>("BT.VALUES");
  if (f.has("EBT.META")) t.emission_bt = get_brightness(f, "EBT", n_bands);

  for (std::uint32_t m = 0; m < n_mat; ++m) {
    MaterialTable mt;
    ByteReader h = f.reader(mat_tag(m, ""));
    mt.name = h.get_string("material name");
    const auto solar = h.get<std::uint32_t>("solar kind");
    const auto emis = h.get<std::uint32_t>("emissivity kind");
    if (solar > 2)
      fail(f.source(), mat_tag(m, "") + ": unknown solar representation " + std::to_string(solar));
    if (emis > 1)
      fail(f.source(),
           mat_tag(m, "") + ": unknown emissivity representation " + std::to_string(emis));
    mt.solar = static_cast<SolarKind>(solar);
    mt.emissivity = static_cast<EmissivityKind>(emis);
    mt.axis_theta_i = get_axis(h);
    mt.axis_p = get_axis(h);
    mt.axis_q = get_axis(h);
    mt.axis_theta_s = get_axis(h);
    mt.floor_radiance = h.get<double>("floor radiance");
    h.expect_end();
    if (mt.solar == SolarKind::kLambertian) mt.lambertian = get_scaled(f, mat_tag(m, ".LAMB"));
    if (mt.solar == SolarKind::kTable) {
      mt.basis = get_scaled(f, mat_tag(m, ".BASIS"));
      mt.weights = get_scaled(f, mat_tag(m, ".WEIGHTS"));
      mt.offset = get_scaled(f, mat_tag(m, ".OFFSET"));
    }
    mt.eps = get_scaled(f, mat_tag(m, ".EPS"));
    // 2.0's coherent part; a 1.x table has none (whatever its sections).
    if (f.version_major() >= 2 && f.has(mat_tag(m, ".COH"))) {
      ByteReader c = f.reader(mat_tag(m, ".COH"));
      mt.axis_coherent = get_axis(c);
      c.expect_end();
      mt.coherent = get_scaled(f, mat_tag(m, ".COH.C"));
    }
    t.materials.push_back(std::move(mt));
  }
  if (any_coherent(t)) {
    ByteReader c = f.reader("COHERENT");
    t.coherent.ifov_rad = c.get<double>("ifov");
    t.coherent.sun_radius_rad = c.get<double>("sun radius");
    t.coherent.normal_margin_rad = c.get<double>("normal margin");
    c.expect_end();
    t.coherent.sun_at_sensor = get_scaled(f, "COHERENT.SUN");
  }
  validate_table(t, f.source());
  return t;
}

CorrectionTable load_table_file(const std::string& path) {
  return load_table(lut::LutFile::read(path));
}

void validate_table(const CorrectionTable& t, const std::string& src) {
  const std::uint32_t nb = t.bands();
  if (nb == 0 || nb > kMaxBands) fail(src, "band count " + std::to_string(nb) + " out of range");
  if (t.fwhm_um.size() != nb) fail(src, "band centre and fwhm counts differ");
  for (std::uint32_t b = 0; b < nb; ++b)
    if (!(t.center_um[b] > 0) || !std::isfinite(t.center_um[b]) || !(t.fwhm_um[b] >= 0) ||
        !std::isfinite(t.fwhm_um[b]))
      fail(src, "band " + std::to_string(b) + ": invalid centre or fwhm");
  auto angle_ok = [](double lo, double hi) {
    return std::isfinite(lo) && std::isfinite(hi) && lo >= 0 && lo <= hi &&
           hi <= 1.5707963267948966;
  };
  if (!angle_ok(t.theta_i_lo, t.theta_i_hi)) fail(src, "invalid theta_i domain");
  if (!angle_ok(t.theta_s_lo, t.theta_s_hi)) fail(src, "invalid theta_s domain");
  if (!(t.glint_threshold > 0 && t.glint_threshold <= 1))
    fail(src, "glint threshold outside (0, 1]");

  check_scaled(t.atmosphere, nb, kAtmosphereColumns, src, "atmosphere table");
  for (std::uint32_t b = 0; b < nb; ++b) {
    const double tau = t.atmosphere.value(b, kColTransmission);
    const double path = t.atmosphere.value(b, kColPathRadiance);
    const double down = t.atmosphere.value(b, kColDownwelling);
    const double sun = t.atmosphere.value(b, kColSolarIrradiance);
    const double sat = t.atmosphere.value(b, kColSaturation);
    if (!(tau > 0 && tau <= 1) || !(path >= 0) || !(down >= 0) || !(sun >= 0) || !(sat > path))
      fail(src, "band " + std::to_string(b) +
                    ": atmosphere out of range (need 0 < tau <= 1, L_path, L_down, E_sun >= 0, "
                    "L_sat > L_path)");
  }

  check_brightness(t.bt, nb, src, "brightness table");
  if (t.has_emission_bt()) check_brightness(t.emission_bt, nb, src, "emission brightness table");

  if (t.materials.empty() || t.materials.size() > kMaxMaterials)
    fail(src, "material count out of range");
  for (std::size_t m = 0; m < t.materials.size(); ++m) {
    const MaterialTable& mt = t.materials[m];
    const std::string who = "material " + std::to_string(m) + " ('" + mt.name + "')";
    for (std::size_t o = 0; o < m; ++o)
      if (t.materials[o].name == mt.name) fail(src, who + ": duplicate name");
    if (mt.solar == SolarKind::kLambertian) {
      check_scaled(mt.lambertian, 1, nb, src, who + " lambertian coefficients");
      for (std::uint32_t b = 0; b < nb; ++b)
        if (!(mt.lambertian.value(0, b) >= 0)) fail(src, who + ": negative lambertian coefficient");
    }
    if (mt.solar == SolarKind::kTable) {
      if (!mt.axis_theta_i.valid() || !mt.axis_p.valid() || !mt.axis_q.valid())
        fail(src, who + ": invalid solar table axis");
      // The table must cover the domain: the theta_i range and the (p, q) box of every view
      // within theta_s_hi.
      const SlopeBox box = slope_box(t.theta_i_lo, t.theta_i_hi, t.theta_s_hi);
      const double tol = 1e-9;
      if (mt.axis_theta_i.lo > t.theta_i_lo + tol || mt.axis_theta_i.hi < t.theta_i_hi - tol ||
          mt.axis_p.lo > box.p_lo + tol || mt.axis_p.hi < box.p_hi - tol || mt.axis_q.lo > tol ||
          mt.axis_q.lo < -tol || mt.axis_q.hi < box.q_hi - tol)
        fail(src, who + ": solar table does not cover the geometry domain");
      const std::uint64_t nodes = std::uint64_t{mt.axis_theta_i.n} * mt.axis_p.n * mt.axis_q.n;
      if (mt.basis.cols == 0 || mt.basis.cols > kMaxRank) fail(src, who + ": rank out of range");
      // Compared in 64 bits: the node count of three 32-bit axis sizes can exceed 2^32, and a
      // truncated count could match a small basis the kernel would then index past its end.
      if (nodes != mt.basis.rows)
        fail(src, who + " basis has " + std::to_string(mt.basis.rows) +
                      " rows, the solar axes need " + std::to_string(nodes));
      check_scaled(mt.basis, mt.basis.rows, mt.basis.cols, src, who + " basis");
      check_scaled(mt.weights, mt.basis.cols, nb, src, who + " weights");
      check_scaled(mt.offset, 1, nb, src, who + " offsets");
      if (!(mt.floor_radiance > 0) || !std::isfinite(mt.floor_radiance))
        fail(src, who + ": floor radiance must be positive");
    }
    const std::uint32_t rows = mt.emissivity == EmissivityKind::kTable ? mt.axis_theta_s.n : 1;
    if (mt.emissivity == EmissivityKind::kTable) {
      if (!mt.axis_theta_s.valid()) fail(src, who + ": invalid emissivity axis");
      if (mt.axis_theta_s.lo > t.theta_s_lo + 1e-9 || mt.axis_theta_s.hi < t.theta_s_hi - 1e-9)
        fail(src, who + ": emissivity table does not cover the geometry domain");
    }
    check_scaled(mt.eps, rows, nb, src, who + " emissivity");
    for (std::uint32_t r = 0; r < rows; ++r)
      for (std::uint32_t b = 0; b < nb; ++b) {
        const double e = mt.eps.value(r, b);
        if (!(e > 0 && e <= 1))
          fail(src, who + ": emissivity " + std::to_string(e) + " outside (0, 1] (band " +
                        std::to_string(b) + ")");
      }
    if (mt.has_coherent()) {
      if (!mt.axis_coherent.valid()) fail(src, who + ": invalid coherent-part axis");
      check_scaled(mt.coherent, mt.axis_coherent.n, nb, src, who + " coherent coefficients");
      for (std::uint32_t r = 0; r < mt.axis_coherent.n; ++r)
        for (std::uint32_t b = 0; b < nb; ++b) {
          const double c = mt.coherent.value(r, b);
          if (!(c >= 0 && c <= 1))
            fail(src, who + ": coherent coefficient " + std::to_string(c) +
                          " outside [0, 1] (band " + std::to_string(b) + ")");
        }
    }
  }
  if (any_coherent(t)) {
    const CoherentGlint& c = t.coherent;
    if (!(c.ifov_rad > 0 && c.ifov_rad < 0.1) ||
        !(c.sun_radius_rad > 0 && c.sun_radius_rad < 0.1) ||
        !(c.normal_margin_rad >= 0 && c.normal_margin_rad < 0.1))
      fail(src,
           "coherent glint: IFOV, sun radius or normal margin out of range (need 0 < IFOV, "
           "sun radius < 0.1 rad, 0 <= margin < 0.1 rad)");
    check_scaled(c.sun_at_sensor, 1, nb, src, "coherent glint sun radiances");
    for (std::uint32_t b = 0; b < nb; ++b)
      if (!(c.sun_at_sensor.value(0, b) >= 0))
        fail(src, "coherent glint: negative sun radiance (band " + std::to_string(b) + ")");
  }
}

}  // namespace brdf::rt
