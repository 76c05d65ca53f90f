#include "host/validate.h"

#include <algorithm>
#include <optional>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <tuple>

#include "host/cube_io.h"
#include "host/flight_inputs.h"
#include "host/pictures.h"
#include "lut/bake/reference.h"
#include "lut/bake/scene.h"
#include "lut/format/lut_file.h"
#include "lut/physics/constants.h"
#include "lut/util/input_error.h"
#include "lut/physics/geometry.h"
#include "lut/runtime/kernel.h"

namespace brdf::host {
namespace {

using Clock = std::chrono::steady_clock;

std::map<std::string, std::string> prov_fields(const std::string& lut_path) {
  const lut::LutFile f = lut::LutFile::read(lut_path);
  std::map<std::string, std::string> out;
  if (!f.has("PROV")) return out;
  std::stringstream ss(f.text("PROV"));
  std::string line;
  while (std::getline(ss, line)) {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) out[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return out;
}

struct PerThread {
  std::vector<BandError> bands;
  double worst_glint = 0, worst_lamb = 0;
  std::uint64_t compared = 0, not_compared = 0, refused = 0, spurious = 0;
  std::vector<WorstPixel> worst;  // kept sorted, at most K
  double seconds = 0;
};

class Validator final : public LineObserver {
 public:
  Validator(const bake::Reference& ref, const ReferenceRho& rho, std::size_t k_worst,
            std::size_t lines, std::size_t samples)
      : ref_(ref), rho_(rho), k_(k_worst), samples_(samples) {
    step_ = map_step(lines);
    rows_ = (lines + step_ - 1) / step_;
    map_.assign(rows_ * samples, NAN);
  }

  void start(unsigned threads, const rt::CorrectionTable& table) override {
    // The table belongs to the replay: keep copies of what finish() needs.
    centers_ = table.center_um;
    for (const auto& m : table.materials) names_.push_back(m.name);
    threads_.assign(threads, PerThread{});
    for (auto& t : threads_) {
      t.bands.assign(table.bands(), BandError{});
      for (std::size_t b = 0; b < table.bands(); ++b) t.bands[b].center_um = table.center_um[b];
    }
  }

  void on_line(const LineView& v, unsigned thread) override {
    const auto t0 = Clock::now();
    PerThread& t = threads_[thread];
    const std::uint32_t skip_pixel =
        rt::kFlagOutsideDomain | rt::kFlagViewBelowHorizon | rt::kFlagInvalidInput;
    for (std::size_t x = 0; x < v.samples; ++x) {
      const std::uint32_t f = v.flags[x];
      const std::uint32_t m = v.material[x];
      if ((f & skip_pixel) || !rho_.has(m)) {
        t.not_compared += v.bands;
        continue;
      }
      const phys::Vec3 wi{v.wi[3 * x], v.wi[3 * x + 1], v.wi[3 * x + 2]};
      const phys::Vec3 ws{v.ws[3 * x], v.ws[3 * x + 1], v.ws[3 * x + 2]};
      // The sun below the local horizon: the reference has no solar term either (solar()
      // returns 0 for cos theta_i <= 0); the scatter geometry wants both directions above it.
      const phys::Vec3 wi_up{wi.x, wi.y, std::max(wi.z, 0.0)};
      const double ni = std::sqrt(wi_up.x * wi_up.x + wi_up.y * wi_up.y + wi_up.z * wi_up.z);
      const phys::ScatterGeometry g =
          phys::make_scatter_geometry(phys::Vec3{wi_up.x / ni, wi_up.y / ni, wi_up.z / ni}, ws);
      const double cos_i = wi.z;
      const double theta_s = std::atan2(g.sin_theta_s, g.cos_theta_s);
      double pixel_worst = -1;
      WorstPixel wp;
      for (std::size_t b = 0; b < v.bands; ++b) {
        const std::size_t o = x * v.bands + b;
        const double lp = static_cast<double>(v.radiance[o]);
        if (!(lp < ref_.band(b).sat) || !std::isfinite(lp)) {
          ++t.not_compared;
          continue;
        }
        // The sun's mirror image (coherent part, lut/runtime/coherent_glint.h): where the
        // reference predicts it saturates the band, the kernel must not give a number either.
        if (cos_i > 0 && ref_.coherent_saturates(m, b, g)) {
          if (std::isfinite(static_cast<double>(v.temperature[o])))
            ++t.spurious;
          else
            ++t.not_compared;
          continue;
        }
        const double ls = cos_i > 0 ? ref_.solar(m, b, g) : 0.0;
        const double rho = rho_(m, b, theta_s);
        const bake::Reference::Inverse r = ref_.invert(b, lp, ls, rho, cos_i);
        const double tk = static_cast<double>(v.temperature[o]);
        const bool ref_has = std::isfinite(r.temperature_K), k_has = std::isfinite(tk);
        if (ref_has && !k_has) {
          // The kernel may refuse a temperature outside its brightness table (flagged).
          if (f & rt::kFlagTemperatureRange)
            ++t.not_compared;
          else
            ++t.refused;
          continue;
        }
        if (!ref_has) {
          if (k_has)
            ++t.spurious;
          else
            ++t.not_compared;
          continue;
        }
        ++t.compared;
        const double err = tk - r.temperature_K;
        BandError& be = t.bands[b];
        if (std::abs(err) > std::abs(be.worst_K)) be.worst_K = err;
        be.sum_sq_K += err * err;
        ++be.n;
        const double rel =
            std::abs(static_cast<double>(v.emission[o]) - r.emission) / std::abs(r.emission);
        be.worst_rel_radiance = std::max(be.worst_rel_radiance, rel);
        t.worst_glint =
            std::max(t.worst_glint, std::abs(static_cast<double>(v.glint[o]) - r.glint));
        const double dk = static_cast<double>(v.lambertian_delta[o]);
        if (std::isfinite(dk) && std::isfinite(r.lambertian_delta_K))
          t.worst_lamb = std::max(t.worst_lamb, std::abs(dk - r.lambertian_delta_K));
        if (std::abs(err) > pixel_worst) {
          pixel_worst = std::abs(err);
          wp.band = b;
          wp.radiance = lp;
          wp.T_reference_K = r.temperature_K;
          wp.T_kernel_K = tk;
          wp.error_K = err;
        }
      }
      if (pixel_worst < 0) continue;
      if (v.line % step_ == 0)
        map_[(v.line / step_) * samples_ + x] = static_cast<float>(pixel_worst);
      if (k_ > 0 && (t.worst.size() < k_ || pixel_worst > std::abs(t.worst.back().error_K))) {
        wp.line = v.line;
        wp.sample = x;
        wp.material = names_[m];
        wp.theta_i_deg = std::acos(std::clamp(cos_i, -1.0, 1.0)) * phys::kRadToDeg;
        wp.theta_s_deg = theta_s * phys::kRadToDeg;
        wp.dphi_deg = std::atan2(g.sin_dphi, g.cos_dphi) * phys::kRadToDeg;
        t.worst.push_back(wp);
        std::sort(t.worst.begin(), t.worst.end(), [](const WorstPixel& a, const WorstPixel& c) {
          return std::abs(a.error_K) > std::abs(c.error_K);
        });
        if (t.worst.size() > k_) t.worst.pop_back();
      }
    }
    t.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }

  void finish(ValidationResult& out) const {
    out.bands.assign(centers_.size(), BandError{});
    for (std::size_t b = 0; b < centers_.size(); ++b) out.bands[b].center_um = centers_[b];
    double sum_sq = 0;
    std::uint64_t n = 0;
    for (const PerThread& t : threads_) {
      for (std::size_t b = 0; b < t.bands.size(); ++b) {
        BandError& o = out.bands[b];
        const BandError& i = t.bands[b];
        if (std::abs(i.worst_K) > std::abs(o.worst_K)) o.worst_K = i.worst_K;
        o.sum_sq_K += i.sum_sq_K;
        o.n += i.n;
        o.worst_rel_radiance = std::max(o.worst_rel_radiance, i.worst_rel_radiance);
      }
      out.worst_glint = std::max(out.worst_glint, t.worst_glint);
      out.worst_lambertian_K = std::max(out.worst_lambertian_K, t.worst_lamb);
      out.compared += t.compared;
      out.not_compared += t.not_compared;
      out.refused += t.refused;
      out.spurious += t.spurious;
      out.reference_seconds += t.seconds;
      out.worst.insert(out.worst.end(), t.worst.begin(), t.worst.end());
    }
    for (const BandError& b : out.bands) {
      out.worst_bt_K = std::max(out.worst_bt_K, std::abs(b.worst_K));
      out.worst_rel_radiance = std::max(out.worst_rel_radiance, b.worst_rel_radiance);
      sum_sq += b.sum_sq_K;
      n += b.n;
    }
    out.rms_bt_K = n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0;
    std::sort(out.worst.begin(), out.worst.end(), [](const WorstPixel& a, const WorstPixel& c) {
      return std::abs(a.error_K) > std::abs(c.error_K);
    });
    if (out.worst.size() > k_) out.worst.resize(k_);
    out.reference_samples_per_s =
        out.reference_seconds > 0 ? static_cast<double>(out.compared) / out.reference_seconds : 0.0;
  }

  const std::vector<float>& map() const { return map_; }
  std::size_t rows() const { return rows_; }
  std::size_t step() const { return step_; }

 private:
  const bake::Reference& ref_;
  const ReferenceRho& rho_;
  std::vector<double> centers_;
  std::vector<std::string> names_;
  std::size_t k_, samples_, step_ = 1, rows_ = 0;
  std::vector<PerThread> threads_;
  std::vector<float> map_;
};

}  // namespace

namespace {

double chebyshev_node(std::size_t j, std::size_t n, double lo, double hi) {
  const double t = std::cos(phys::kPi * (static_cast<double>(j) + 0.5) / static_cast<double>(n));
  return 0.5 * (lo + hi) + 0.5 * (hi - lo) * t;
}

std::vector<double> chebyshev_fit(const std::vector<double>& values) {
  const std::size_t n = values.size();
  std::vector<double> c(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    double s = 0;
    for (std::size_t j = 0; j < n; ++j)
      s += values[j] * std::cos(phys::kPi * static_cast<double>(k) *
                                (static_cast<double>(j) + 0.5) / static_cast<double>(n));
    c[k] = 2.0 * s / static_cast<double>(n);
  }
  return c;
}

double chebyshev_eval(const std::vector<double>& c, double lo, double hi, double x) {
  if (c.empty()) return 0.0;
  // Guard: a degenerate range (one theta_s) is the constant c_0 / 2.
  if (!(hi > lo)) return 0.5 * c[0];
  const double t = std::clamp((2 * x - lo - hi) / (hi - lo), -1.0, 1.0);
  // Clenshaw recurrence for c_0/2 + sum_k c_k T_k(t).
  double b1 = 0, b2 = 0;
  for (std::size_t k = c.size(); k-- > 1;) {
    const double b0 = 2 * t * b1 - b2 + c[k];
    b2 = b1;
    b1 = b0;
  }
  return t * b1 - b2 + 0.5 * c[0];
}

}  // namespace

ReferenceRho::ReferenceRho(const bake::Reference& ref, double lo, double hi, std::vector<bool> used,
                           double tolerance, unsigned threads)
    : lo_(lo), hi_(hi) {
  const auto t0 = Clock::now();
  const std::size_t nm = ref.scene().materials.size(), nb = ref.bands();
  if (used.empty()) used.assign(nm, true);
  c_.assign(nm, {});
  std::vector<std::pair<std::size_t, std::size_t>> jobs;
  for (std::size_t m = 0; m < nm && m < used.size(); ++m)
    if (used[m]) {
      c_[m].resize(nb);
      for (std::size_t b = 0; b < nb; ++b) jobs.push_back({m, b});
    }
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  auto work = [&] {
    for (std::size_t j; (j = next.fetch_add(1)) < jobs.size();) {
      const auto [m, b] = jobs[j];
      double err = 0;
      std::size_t n = 12;
      std::vector<double> c;
      for (;; n *= 2) {
        std::vector<double> v(n);
        for (std::size_t k = 0; k < n; ++k) v[k] = ref.rho_h(m, b, chebyshev_node(k, n, lo, hi));
        c = chebyshev_fit(v);
        err = 0;
        const double checks[] = {
            lo, hi, 0.5 * (chebyshev_node(n / 3, n, lo, hi) + chebyshev_node(n / 3 + 1, n, lo, hi)),
            0.5 *
                (chebyshev_node(2 * n / 3, n, lo, hi) + chebyshev_node(2 * n / 3 + 1, n, lo, hi))};
        for (double t : checks)
          err = std::max(err, std::abs(chebyshev_eval(c, lo, hi, t) - ref.rho_h(m, b, t)));
        if (err <= tolerance || n >= 48 || !(hi > lo)) break;
      }
      std::lock_guard<std::mutex> lock(mu);
      c_[m][b] = std::move(c);
      error_ = std::max(error_, err);
      nodes_ = std::max(nodes_, static_cast<int>(n));
    }
  };
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < std::max(1u, threads); ++i) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  seconds_ = std::chrono::duration<double>(Clock::now() - t0).count();
}

double ReferenceRho::operator()(std::size_t m, std::size_t b, double theta_s) const {
  return chebyshev_eval(c_[m][b], lo_, hi_, theta_s);
}

double BandError::rms_K() const { return n ? std::sqrt(sum_sq_K / static_cast<double>(n)) : 0.0; }

std::pair<double, double> declared_budget(const std::string& lut_path) {
  const auto prov = prov_fields(lut_path);
  const auto a = prov.find("budget_bt_K"), b = prov.find("budget_relative_radiance");
  if (a == prov.end() || b == prov.end())
    throw InputError(lut_path +
                     ": the table declares no error budget (PROV budget_bt_K, "
                     "budget_relative_radiance)");
  return {std::stod(a->second), std::stod(b->second)};
}

ValidationResult validate(const ReplayInputs& in, const ReplayOptions& opt,
                          const ValidationOptions& vopt, ReplayStats* replay_stats) {
  ValidationResult out;
  std::tie(out.budget_bt_K, out.budget_relative_radiance) = declared_budget(in.lut);
  std::string scene_path = vopt.scene;
  if (scene_path.empty()) {
    const auto prov = prov_fields(in.lut);
    const auto it = prov.find("scene_file");
    if (it == prov.end() || !std::filesystem::exists(it->second))
      throw InputError(in.lut + ": the scene it was baked from (" +
                       (it == prov.end() ? std::string("not recorded") : it->second) +
                       ") is not at hand: give it with --scene");
    scene_path = it->second;
  }
  out.scene = scene_path;
  const bake::Scene scene = bake::read_scene(scene_path);
  const rt::CorrectionTable table = rt::load_table_file(in.lut);
  if (scene.bands.size() != table.bands() || scene.materials.size() != table.materials.size())
    throw InputError(scene_path + ": " + std::to_string(scene.bands.size()) + " bands and " +
                     std::to_string(scene.materials.size()) + " materials, " + in.lut + " has " +
                     std::to_string(table.bands()) + " and " +
                     std::to_string(table.materials.size()));
  const bake::Reference ref(scene);

  // Materials in use.
  std::vector<bool> used(table.materials.size(), false);
  if (!in.materials.empty()) {
    CubeReader probe(in.cube);
    AuxRaster mats(in.materials, probe.samples(), probe.lines(), "materials");
    std::vector<double> v;
    for (std::size_t l = 0; l < probe.lines(); l += 256) {
      const std::size_t n = std::min<std::size_t>(256, probe.lines() - l);
      mats.read_lines(l, n, v);
      for (double m : v)
        if (m >= 0 && m < static_cast<double>(used.size()))
          used[static_cast<std::size_t>(m)] = true;
    }
  } else {
    // Resolved exactly as the replay resolves it.
    CubeReader probe(in.cube);
    for (std::size_t m = 0; m < table.materials.size(); ++m) {
      const bool named = in.material == table.materials[m].name || in.material == std::to_string(m);
      const auto f = probe.header().field("lut material");
      const bool header =
          in.material.empty() && f && f->find(table.materials[m].name) != std::string::npos;
      if (named || header || (in.material.empty() && !f && table.materials.size() == 1))
        used[m] = true;
    }
  }

  const unsigned nt = std::max(1u, opt.threads ? opt.threads : std::thread::hardware_concurrency());
  bool reuse = vopt.rho != nullptr && vopt.rho->covers(table.theta_s_lo, table.theta_s_hi);
  for (std::size_t m = 0; reuse && m < used.size(); ++m) reuse = !used[m] || vopt.rho->has(m);
  std::optional<ReferenceRho> own;
  if (!reuse) own.emplace(ref, table.theta_s_lo, table.theta_s_hi, used, vopt.rho_tolerance, nt);
  const ReferenceRho& rho = reuse ? *vopt.rho : *own;
  out.reference_rho_error = rho.measured_error();
  out.reference_rho_nodes = rho.nodes();
  out.reference_setup_seconds = rho.seconds();

  CubeReader probe(in.cube);
  const std::size_t nl = opt.max_lines ? std::min(opt.max_lines, probe.lines()) : probe.lines();
  Validator v(ref, rho, vopt.worst_pixels, nl, probe.samples());
  ReplayOptions o = opt;
  if (o.label == "replay") o.label = "validate";
  const ReplayStats rs = replay(in, o, &v);
  if (replay_stats) *replay_stats = rs;
  v.finish(out);
  out.passed = out.worst_bt_K <= out.budget_bt_K &&
               out.worst_rel_radiance <= out.budget_relative_radiance && out.refused == 0 &&
               out.spurious == 0;
  if (vopt.error_map && opt.pictures) {
    MapStyle s = map_orientation(rs, v.step());
    s.title = "Kernel minus reference: max |dT| over bands";
    s.units = "K";
    s.scale = ColorScale::kMagma;
    s.lo = 0.0;
    s.hi = std::max(out.budget_bt_K, out.worst_bt_K);
    char note[160];
    std::snprintf(note, sizeof note, "budget %.3g K; worst %.3g K (circled: the %zu worst pixels)",
                  out.budget_bt_K, out.worst_bt_K, out.worst.size());
    s.note = note;
    for (const WorstPixel& w : out.worst) s.marks.push_back({w.sample, w.line});
    out.error_map = (std::filesystem::path(opt.out_dir) / (opt.prefix + "_error_map.png")).string();
    write_map_png(out.error_map, v.map(), v.rows(), probe.samples(), s);
  }
  return out;
}

std::string format_validation_summary(const ValidationResult& v) {
  std::ostringstream o;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "validation against the reference chain (%s): %llu band samples compared, %llu "
                "not compared (flagged)\n",
                v.scene.c_str(), static_cast<unsigned long long>(v.compared),
                static_cast<unsigned long long>(v.not_compared));
  o << buf;
  std::snprintf(
      buf, sizeof buf,
      "temperature error: worst %.3g K, RMS %.3g K (budget %.3g K); relative radiance: "
      "worst %.3g (budget %.3g); glint: worst %.3g; Lambertian difference: worst %.3g K\n",
      v.worst_bt_K, v.rms_bt_K, v.budget_bt_K, v.worst_rel_radiance, v.budget_relative_radiance,
      v.worst_glint, v.worst_lambertian_K);
  o << buf;
  if (v.refused || v.spurious) {
    std::snprintf(buf, sizeof buf, "FAILURES: %llu samples refused by the kernel, %llu spurious\n",
                  static_cast<unsigned long long>(v.refused),
                  static_cast<unsigned long long>(v.spurious));
    o << buf;
  }
  std::snprintf(
      buf, sizeof buf,
      "reference: %.3g samples/s per core; rho_H interpolant %d nodes, measured error %.2g\n",
      v.reference_samples_per_s, v.reference_rho_nodes, v.reference_rho_error);
  o << buf;
  for (std::size_t i = 0; i < v.worst.size() && i < 5; ++i) {
    const WorstPixel& w = v.worst[i];
    std::snprintf(buf, sizeof buf,
                  "  worst %zu: line %zu sample %zu band %zu (%s) theta_i %.2f theta_s %.2f dphi "
                  "%.1f deg: %+.3g K\n",
                  i + 1, w.line, w.sample, w.band, w.material.c_str(), w.theta_i_deg, w.theta_s_deg,
                  w.dphi_deg, w.error_K);
    o << buf;
  }
  if (!v.error_map.empty()) o << "picture: " << v.error_map << "\n";
  o << (v.passed ? "PASS: within the table's declared budget\n"
                 : "FAIL: the table's declared budget is exceeded\n");
  return o.str();
}

void write_report(const std::string& path, const std::string& title, const ReplayInputs& in,
                  const ReplayStats& r, const ValidationResult* v,
                  const std::vector<std::string>& notes) {
  std::ostringstream o;
  char buf[512];
  o << "# " << title << "\n\n";
  o << "- cube: `" << in.cube << "` (" << r.lines << " lines x " << r.samples << " samples x "
    << r.bands << " bands)\n";
  o << "- table: `" << in.lut << "`\n";
  o << "- geometry: "
    << (in.geometry.empty()
            ? "navigation `" + in.nav + "` through the firmware sensor model and ephemeris"
            : "the geometry product `" + in.geometry + "`");
  if (in.geometry.empty() && !r.geometry_note.empty()) o << "; " << r.geometry_note;
  o << "\n";
  if (!r.calibration_note.empty()) o << "- counts: " << r.calibration_note << "\n";
  o << "- materials: " << r.material_note << "\n";
  for (const auto& n : notes) o << "- " << n << "\n";
  o << "\n## Speed and error\n\n";
  o << "| path | throughput (pixel-band samples/s) | worst abs dT (K) | RMS dT (K) | worst rel. "
       "radiance |\n";
  o << "|---|---|---|---|---|\n";
  if (v)
    std::snprintf(buf, sizeof buf,
                  "| fixed-point kernel (per core) | %.3g | %.3g | %.3g | %.3g |\n",
                  r.kernel_samples_per_s, v->worst_bt_K, v->rms_bt_K, v->worst_rel_radiance);
  else
    std::snprintf(buf, sizeof buf, "| fixed-point kernel (per core) | %.3g | - | - | - |\n",
                  r.kernel_samples_per_s);
  o << buf;
  std::snprintf(buf, sizeof buf, "| %s (%u threads, with I/O) | %.3g | | | |\n",
                v ? "replay and reference, end to end" : "replay end to end", r.threads,
                r.total_samples_per_s);
  o << buf;
  if (v) {
    std::snprintf(buf, sizeof buf,
                  "| double-precision reference (per core) | %.3g | 0 (by definition) | 0 | 0 |\n",
                  v->reference_samples_per_s);
    o << buf;
    if (v->reference_samples_per_s > 0) {
      std::snprintf(buf, sizeof buf, "\nThe kernel is %.0fx faster than the reference per core.\n",
                    r.kernel_samples_per_s / v->reference_samples_per_s);
      o << buf;
    }
    std::snprintf(
        buf, sizeof buf,
        "\nDeclared budget: %g K, %g relative radiance. Result: **%s** (%llu band "
        "samples compared, %llu flagged and not compared, %llu refused, %llu spurious).\n",
        v->budget_bt_K, v->budget_relative_radiance, v->passed ? "PASS" : "FAIL",
        static_cast<unsigned long long>(v->compared),
        static_cast<unsigned long long>(v->not_compared),
        static_cast<unsigned long long>(v->refused), static_cast<unsigned long long>(v->spurious));
    o << buf;
    std::snprintf(buf, sizeof buf,
                  "Reference rho_H: Chebyshev interpolant of exact HDR integrals, %d nodes, "
                  "measured error %.2g (setup %.1f s).\n",
                  v->reference_rho_nodes, v->reference_rho_error, v->reference_setup_seconds);
    o << buf;
    o << "\n## Error per band\n\n| band | centre (um) | worst dT (K) | RMS dT (K) | worst rel. "
         "radiance | samples |\n|---|---|---|---|---|---|\n";
    for (std::size_t b = 0; b < v->bands.size(); ++b) {
      const BandError& e = v->bands[b];
      std::snprintf(buf, sizeof buf, "| %zu | %.4f | %+.3g | %.3g | %.3g | %llu |\n", b,
                    e.center_um, e.worst_K, e.rms_K(), e.worst_rel_radiance,
                    static_cast<unsigned long long>(e.n));
      o << buf;
    }
    o << "\n## Worst pixels\n\n| line | sample | band | material | theta_i (deg) | theta_s (deg) | "
         "dphi (deg) | L_p | T ref (K) | T kernel (K) | dT (K) "
         "|\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const WorstPixel& w : v->worst) {
      std::snprintf(buf, sizeof buf,
                    "| %zu | %zu | %zu | %s | %.3f | %.3f | %.2f | %.6g | %.6f | %.6f | %+.3g |\n",
                    w.line, w.sample, w.band, w.material.c_str(), w.theta_i_deg, w.theta_s_deg,
                    w.dphi_deg, w.radiance, w.T_reference_K, w.T_kernel_K, w.error_K);
      o << buf;
    }
  }
  o << "\n## Masking\n\n";
  std::snprintf(buf, sizeof buf,
                "%llu of %llu pixels masked: invalid input %llu, saturated %llu, outside the "
                "table's domain %llu, non-physical %llu. Glint-masked: %llu.\n",
                static_cast<unsigned long long>(r.masked_pixels),
                static_cast<unsigned long long>(r.pixels),
                static_cast<unsigned long long>(r.invalid_input_pixels),
                static_cast<unsigned long long>(r.saturated_pixels),
                static_cast<unsigned long long>(r.outside_domain_pixels),
                static_cast<unsigned long long>(r.nonphysical_pixels),
                static_cast<unsigned long long>(r.glint_pixels));
  o << buf;
  o << "\n## Products and pictures\n\n";
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto rel = [&](const std::string& p) {
    return std::filesystem::relative(p, dir.empty() ? "." : dir).string();
  };
  for (const auto& p : r.products) o << "- `" << rel(p) << "`\n";
  o << "\n";
  for (const auto& p : r.pictures)
    o << "![" << std::filesystem::path(p).stem().string() << "](" << rel(p) << ")\n\n";
  if (v && !v->error_map.empty()) o << "![error map](" << rel(v->error_map) << ")\n";
  std::ofstream f(path);
  if (!f) throw InputError(path + ": cannot write the report");
  f << o.str();
}

}  // namespace brdf::host
