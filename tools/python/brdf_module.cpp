// brdf_lwir._brdf: the C++ libraries of the `brdf` command on numpy arrays (pybind11).
//
// Conventions are the command line's: angles in degrees at this interface (radians only where a
// name says _rad), wavelengths in um, BRDF in 1/sr, radiance in W m^-2 sr^-1 um^-1,
// temperatures in K; local surface frame with z the macro-surface normal, w_i towards the
// source, w_s towards the observer, phi_i = 0 and in-plane forward scatter (specular) at
// phi_s = 180 deg; index of refraction n + i kappa, kappa >= 0.
//
// Every loop over array elements, and every long call (fit, bake, replay), runs with the GIL
// released: inputs are first converted (GIL held) to contiguous float64 arrays (float32 for
// radiance), outputs allocated, then the C++ loop runs on raw pointers only.
//
// Errors: phys::InputError becomes brdf_lwir.InputError and lut::FormatError becomes
// brdf_lwir.FormatError (both ValueError subclasses) with the C++ message unchanged. Array
// element checks follow `brdf eval`'s row checks word for word, with "element K" (the flat
// index into the broadcast inputs) where the command line says "FILE:LINE".
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "host/cube_io.h"
#include "host/flight_inputs.h"
#include "host/replay.h"
#include "host/validate.h"
#include "lut/bake/baker.h"
#include "lut/bake/scene.h"
#include "lut/fit/fit_output.h"
#include "lut/fit/fit_request.h"
#include "lut/fit/fit_spec.h"
#include "lut/fit/fitter.h"
#include "lut/fit/measurements.h"
#include "lut/format/errors.h"
#include "lut/io/csv.h"
#include "lut/io/model_toml.h"
#include "lut/io/nk_yaml.h"
#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "lut/physics/reflectance.h"
#include "lut/runtime/correction_table.h"
#include "lut/runtime/kernel.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace brdf::python {
namespace {

using phys::InputError;
using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using FArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using U32Array = py::array_t<std::uint32_t, py::array::c_style | py::array::forcecast>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// Arrays

// Inputs broadcast against each other (numpy rules), each as a contiguous float64 array.
struct Columns {
  std::vector<DArray> arrays;
  std::vector<py::ssize_t> shape;
  std::size_t size = 0;
  const double* data(std::size_t k) const { return arrays[k].data(); }
};

Columns broadcast_columns(const std::vector<py::object>& in) {
  py::module_ np = py::module_::import("numpy");
  py::list as;
  for (const auto& o : in) as.append(np.attr("asarray")(o, "dtype"_a = "float64"));
  py::tuple b = np.attr("broadcast_arrays")(*as);
  Columns c;
  // np.array (not ascontiguousarray, which makes 0-d inputs 1-d) keeps scalars 0-d; copy=False
  // hands an input that is already C-contiguous float64 through without a copy (a broadcast
  // view with zero strides is not contiguous and is copied).
  for (auto item : b)
    c.arrays.push_back(
        np.attr("array")(item, "dtype"_a = "float64", "order"_a = "C", "copy"_a = false)
            .cast<DArray>());
  const DArray& first = c.arrays.front();
  c.shape.assign(first.shape(), first.shape() + first.ndim());
  c.size = static_cast<std::size_t>(first.size());
  return c;
}

std::string element(std::size_t k) { return "element " + std::to_string(k) + ": "; }

// The checks of `brdf eval`'s geometry rows (tools/brdf/geometry_rows.cpp), same words.
void check_number(double v, std::size_t k, const char* name) {
  if (std::isnan(v)) throw InputError(element(k) + "field '" + name + "' is NaN");
}
void check_wavelength(double v, std::size_t k) {
  check_number(v, k, "wavelength_um");
  if (!(v > 0.0) || std::isinf(v))
    throw InputError(element(k) + "field 'wavelength_um' = " + io::format_double(v) +
                     " must be a positive wavelength in um");
}
void check_azimuth(double v, std::size_t k, const char* name) {
  check_number(v, k, name);
  if (std::isinf(v)) throw InputError(element(k) + "field '" + name + "' is infinite");
}
// Returns true when the direction is at or below the horizon (no value is defined there).
bool check_polar(double v, std::size_t k, const char* name) {
  check_azimuth(v, k, name);
  if (v < 0.0)
    throw InputError(element(k) + "field '" + name + "' = " + io::format_double(v) +
                     " is negative (theta is measured from the normal, 0..90 deg)");
  return v >= 90.0;
}

py::array_t<double> new_array(const std::vector<py::ssize_t>& shape) {
  return py::array_t<double>(shape);
}

template <class T>
py::array_t<T> vector_array(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// ---------------------------------------------------------------------------------------------
// Models

struct Model {
  std::shared_ptr<const phys::BrdfModel> impl;
  std::string source;  // the model file, or "" when built from arguments
};

py::dict param_dict(const phys::ParamInfo& p) {
  return py::dict("name"_a = p.name, "units"_a = p.units, "default"_a = p.default_value,
                  "min"_a = p.min_value, "max"_a = p.max_value, "min_exclusive"_a = p.min_exclusive,
                  "max_exclusive"_a = p.max_exclusive, "description"_a = p.description);
}

py::dict option_dict(const phys::OptionInfo& o) {
  return py::dict("name"_a = o.name, "choices"_a = o.choices, "default"_a = o.default_value,
                  "description"_a = o.description);
}

py::dict info_dict(const phys::ModelInfo& i) {
  py::list params, options, flags;
  for (const auto& p : i.params) params.append(param_dict(p));
  for (const auto& o : i.options) options.append(option_dict(o));
  for (const auto& o : i.flags) flags.append(option_dict(o));
  return py::dict("name"_a = i.name, "equation"_a = i.equation, "summary"_a = i.summary,
                  "params"_a = params, "options"_a = options, "flags"_a = flags,
                  "uses_index"_a = i.uses_index, "reciprocal"_a = i.reciprocal,
                  "energy_conserving"_a = i.energy_conserving, "notes"_a = i.notes);
}

Model model_from_file(const std::string& path) {
  return Model{std::shared_ptr<const phys::BrdfModel>(io::load_model(path)), path};
}

Model model_from_toml(const std::string& text, const std::string& base_dir,
                      const std::string& source) {
  const io::ModelFile file = io::parse_model_file(text, source, base_dir);
  return Model{std::shared_ptr<const phys::BrdfModel>(io::make_model(file)), ""};
}

// Model("cook-torrance", rho_s=0.25, m=0.02, n=4.06, kappa=12.5, distribution="beckmann",
// renormalize=True, nk_file="Ni.yml"): numbers are parameters, strings options, booleans flags,
// exactly as the keys of a model file.
Model model_from_arguments(const std::string& name, const py::kwargs& kwargs) {
  phys::ModelSpec spec;
  spec.model = name;
  for (auto item : kwargs) {
    const std::string key = item.first.cast<std::string>();
    py::handle v = item.second;
    if (key == "nk_file") {
      spec.index = io::read_nk_yaml(v.cast<std::string>());
    } else if (py::isinstance<py::bool_>(v)) {
      spec.flags[key] = v.cast<bool>();
    } else if (py::isinstance<py::str>(v)) {
      spec.options[key] = v.cast<std::string>();
    } else if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v) ||
               py::hasattr(v, "__float__")) {
      spec.params[key] = v.cast<double>();
    } else {
      throw InputError("model '" + name + "': key '" + key +
                       "' must be a number (parameter), a string (option) or a boolean (flag)");
    }
  }
  return Model{std::shared_ptr<const phys::BrdfModel>(phys::make_model(spec)), ""};
}

// f_r at every element of the broadcast inputs (1/sr); NaN where theta_i or theta_s >= 90 deg
// (`brdf eval` leaves those rows empty).
// A 0-d result as a Python float (numpy's convention for scalar inputs), else the array.
py::object scalar_or_array(py::array_t<double> a) {
  if (a.ndim() == 0) return py::float_(*a.data());
  return py::object(std::move(a));
}

py::object model_eval(const Model& m, py::object wavelength_um, py::object theta_i_deg,
                      py::object phi_i_deg, py::object theta_s_deg, py::object phi_s_deg) {
  const Columns c =
      broadcast_columns({wavelength_um, theta_i_deg, phi_i_deg, theta_s_deg, phi_s_deg});
  py::array_t<double> out = new_array(c.shape);
  double* f_r_per_sr = out.mutable_data();
  const double *wavelength = c.data(0), *theta_i = c.data(1), *phi_i = c.data(2),
               *theta_s = c.data(3), *phi_s = c.data(4);
  const phys::BrdfModel& model = *m.impl;
  {
    py::gil_scoped_release release;
    for (std::size_t k = 0; k < c.size; ++k) {
      check_wavelength(wavelength[k], k);
      bool grazing = check_polar(theta_i[k], k, "theta_i_deg");
      check_azimuth(phi_i[k], k, "phi_i_deg");
      grazing = check_polar(theta_s[k], k, "theta_s_deg") || grazing;
      check_azimuth(phi_s[k], k, "phi_s_deg");
      if (grazing) {
        f_r_per_sr[k] = kNaN;
        continue;
      }
      try {
        f_r_per_sr[k] = model.eval(
            phys::scatter_geometry_deg(theta_i[k], phi_i[k], theta_s[k], phi_s[k]), wavelength[k]);
      } catch (const InputError& e) { throw InputError(element(k) + e.what()); }
    }
  }
  return scalar_or_array(std::move(out));
}

// eq 28 (dhr) or eqs 1, 29 (hdr) at every element; NaN where theta >= 90 deg.
py::object model_reflectance(const Model& m, bool hemispherical_directional,
                             py::object wavelength_um, py::object theta_deg, py::object phi_deg,
                             double rel_tol, bool full) {
  const Columns c = broadcast_columns({wavelength_um, theta_deg, phi_deg});
  py::array_t<double> value = new_array(c.shape), error = new_array(c.shape);
  py::array_t<std::int64_t> evaluations(c.shape);
  py::array_t<bool> converged(c.shape);
  double *v = value.mutable_data(), *e = error.mutable_data();
  std::int64_t* n = evaluations.mutable_data();
  bool* ok = converged.mutable_data();
  const double *w = c.data(0), *th = c.data(1), *ph = c.data(2);
  const char* theta_name = hemispherical_directional ? "theta_s_deg" : "theta_i_deg";
  const char* phi_name = hemispherical_directional ? "phi_s_deg" : "phi_i_deg";
  phys::ReflectanceOptions options;
  options.rel_tol = rel_tol;
  const phys::BrdfModel& model = *m.impl;
  {
    py::gil_scoped_release release;
    for (std::size_t k = 0; k < c.size; ++k) {
      check_wavelength(w[k], k);
      const bool grazing = check_polar(th[k], k, theta_name);
      check_azimuth(ph[k], k, phi_name);
      if (grazing) {
        v[k] = e[k] = kNaN;
        n[k] = 0;
        ok[k] = false;
        continue;
      }
      try {
        const double theta_rad = th[k] * phys::kDegToRad, phi_rad = ph[k] * phys::kDegToRad;
        const phys::ReflectanceResult r = hemispherical_directional
                                              ? phys::hdr(model, theta_rad, phi_rad, w[k], options)
                                              : phys::dhr(model, theta_rad, phi_rad, w[k], options);
        v[k] = r.value;
        e[k] = r.error_estimate;
        n[k] = r.evaluations;
        ok[k] = r.converged;
      } catch (const InputError& ex) { throw InputError(element(k) + ex.what()); }
    }
  }
  if (!full) return scalar_or_array(std::move(value));
  return py::dict("value"_a = value, "error_estimate"_a = error, "evaluations"_a = evaluations,
                  "converged"_a = converged);
}

// ---------------------------------------------------------------------------------------------
// Fitting (the flow of `brdf fit`: lut/fit/fit_request.h)

using FitOutcome = fit::FitRun;

// Arrays -> the measurement CSV text, 17 significant digits (exact round trip), so that the
// rows are checked by the same reader as a file's. Line L of the text is row L - 2.
std::string columns_csv(const py::dict& columns) {
  static const char* kNames[] = {"wavelength_um", "theta_i_deg", "phi_i_deg",
                                 "theta_s_deg",   "phi_s_deg",   "brdf_per_sr"};
  std::vector<py::object> in;
  std::string header;
  for (const char* name : kNames) {
    if (!columns.contains(name))
      throw InputError(std::string("data: missing column '") + name + "'");
    in.push_back(columns[name]);
    header += (header.empty() ? "" : ",") + std::string(name);
  }
  const bool with_sigma = columns.contains("sigma_per_sr");
  if (with_sigma) {
    in.push_back(columns["sigma_per_sr"]);
    header += ",sigma_per_sr";
  }
  const Columns c = broadcast_columns(in);
  std::string text = header + "\n";
  char buf[32];
  for (std::size_t k = 0; k < c.size; ++k) {
    for (std::size_t j = 0; j < c.arrays.size(); ++j) {
      std::snprintf(buf, sizeof buf, "%.17g", c.data(j)[k]);
      text += (j ? "," : "") + std::string(buf);
    }
    text += "\n";
  }
  return text;
}

// brdf_lwir.fit's arguments as a fit request (lut/fit/fit_request.h runs the flow).
std::shared_ptr<FitOutcome> run_fit(const std::string& data_path, const py::object& columns,
                                    const std::string& model_arg, const std::string& metric,
                                    const std::string& loss, double loss_scale, bool use_sigma,
                                    std::uint64_t seed, int starts, int max_iterations,
                                    const std::string& fix, const std::string& free_list,
                                    const std::string& start, const std::string& bounds,
                                    const std::string& law, bool drop_bad,
                                    std::optional<double> min_brdf_per_sr,
                                    double exclude_specular_deg) {
  fit::FitRequest request;
  request.data_path = data_path;
  if (data_path.empty()) request.csv_text = columns_csv(columns.cast<py::dict>());
  request.model = model_arg;
  request.free_list = free_list;
  request.fix_list = fix;
  request.start_list = start;
  request.bounds_list = bounds;
  request.law_list = law;
  request.metric = metric;
  request.loss = loss;
  request.loss_scale = loss_scale;
  request.use_sigma = use_sigma;
  request.seed = seed;
  request.starts = starts;
  request.max_iterations = max_iterations;
  request.drop_bad = drop_bad;
  request.min_brdf_per_sr = min_brdf_per_sr;
  request.exclude_specular_deg = exclude_specular_deg;
  const fit::FitRequestNames names{"drop_bad=True", "min_brdf_per_sr", "exclude_specular_deg",
                                   "loss_scale",    "starts",          ""};
  py::gil_scoped_release release;
  return std::make_shared<FitOutcome>(fit::run_fit_request(request, names));
}

py::dict stats_dict(const fit::ResidualStats& s) {
  return py::dict("key"_a = s.key, "n"_a = s.n, "d"_a = s.d, "rms_relative"_a = s.rms_relative,
                  "max_abs_relative"_a = s.max_abs_relative,
                  "mean_metric_residual"_a = s.mean_metric_residual,
                  "rms_metric_residual"_a = s.rms_metric_residual, "r2"_a = s.r2);
}

// ---------------------------------------------------------------------------------------------
// Baking

py::dict error_dict(const bake::ErrorStats& e) {
  return py::dict("worst_bt_K"_a = e.worst_bt_K, "rms_bt_K"_a = e.rms_bt_K(),
                  "worst_rel_radiance"_a = e.worst_rel_radiance, "worst_glint"_a = e.worst_glint,
                  "worst_lambertian_K"_a = e.worst_lambertian_K, "n_samples"_a = e.n_samples,
                  "n_saturated"_a = e.n_saturated, "n_refused"_a = e.n_refused,
                  "n_outside_flags"_a = e.n_outside_flags);
}

py::dict run_bake(const std::string& scene_path, const std::string& out, std::uint32_t max_rank,
                  std::uint64_t seed, int check_theta_s, int check_geometries,
                  int check_temperatures, bool quiet) {
  if (max_rank < 1 || max_rank > 16) throw InputError("max_rank must be 1..16");
  if (check_theta_s < 2 || check_geometries < 1 || check_temperatures < 1)
    throw InputError("check sample counts must be positive (theta_s at least 2)");
  bake::BakeOptions opt;
  opt.max_rank = max_rank;
  opt.check.seed = seed;
  opt.check.theta_s_samples = check_theta_s;
  opt.check.geometries_per_theta_s = check_geometries;
  opt.check.temperatures = check_temperatures;
  if (!quiet) opt.log = &std::cerr;
  bake::BakeResult r;
  {
    py::gil_scoped_release release;
    const bake::Scene scene = bake::read_scene(scene_path);
    r = bake::bake(scene, opt);
    bake::write_lut(r, scene, out, opt.tool_version);
  }
  py::list materials;
  for (const auto& m : r.materials)
    materials.append(py::dict("name"_a = m.name, "solar"_a = m.solar, "solar_why"_a = m.solar_why,
                              "emissivity"_a = m.emissivity, "emissivity_why"_a = m.emissivity_why,
                              "rank"_a = m.rank, "n_theta_s"_a = m.n_theta_s, "bytes"_a = m.bytes,
                              "max_solar_effect_K"_a = m.max_solar_effect_K,
                              "error"_a = error_dict(m.error), "rounds"_a = m.rounds));
  return py::dict("path"_a = out, "meets_budget"_a = r.meets_budget, "seconds"_a = r.seconds,
                  "report"_a = r.report, "error"_a = error_dict(r.error), "materials"_a = materials,
                  "table_bytes"_a = bake::table_bytes(r.table), "bt_why"_a = r.bt_why);
}

// ---------------------------------------------------------------------------------------------
// Tables and the correction kernel

// A loaded table and its corrector (which keeps a reference to it: never moved after load).
struct Table {
  rt::CorrectionTable table;
  std::unique_ptr<rt::Corrector> corrector;
  std::string path;
};

std::shared_ptr<Table> load_table(const std::string& path) {
  auto t = std::make_shared<Table>();
  {
    py::gil_scoped_release release;
    t->table = rt::load_table_file(path);
  }
  t->corrector = std::make_unique<rt::Corrector>(t->table);
  t->path = path;
  return t;
}

std::uint32_t material_index(const Table& t, const py::handle& material) {
  if (py::isinstance<py::str>(material)) {
    const std::string name = material.cast<std::string>();
    for (std::size_t m = 0; m < t.table.materials.size(); ++m)
      if (t.table.materials[m].name == name) return static_cast<std::uint32_t>(m);
    std::string names;
    for (const auto& m : t.table.materials) names += (names.empty() ? "" : ", ") + m.name;
    throw InputError(t.path + ": no material '" + name + "' in the table (it has " + names + ")");
  }
  return material.cast<std::uint32_t>();
}

// The kernel on a block in the kernel's order: radiance (lines, pixels, bands) float32, w_i and
// w_s (lines, pixels, 3) unit vectors in the local surface frame, material (lines, pixels).
// Per pixel exactly what host::replay does: rt::prepare_geometry(w_i, w_s), then
// rt::Corrector::correct_pixel. Returns the four products (lines, pixels, bands) float32 and the
// kernel's flags (lines, pixels) uint32.
py::dict correct_bip(const Table& t, const FArray& radiance, const DArray& wi, const DArray& ws,
                     const U32Array& material) {
  if (radiance.ndim() != 3)
    throw InputError("radiance must have 3 dimensions (lines, pixels, bands), it has " +
                     std::to_string(radiance.ndim()));
  const auto nl = static_cast<std::size_t>(radiance.shape(0));
  const auto np_ = static_cast<std::size_t>(radiance.shape(1));
  const auto nb = static_cast<std::size_t>(radiance.shape(2));
  if (nb != t.table.bands())
    throw InputError(t.path + ": the table has " + std::to_string(t.table.bands()) +
                     " bands, the radiance block has " + std::to_string(nb));
  auto check_vectors = [&](const DArray& a, const char* name) {
    if (a.ndim() != 3 || static_cast<std::size_t>(a.shape(0)) != nl ||
        static_cast<std::size_t>(a.shape(1)) != np_ || a.shape(2) != 3)
      throw InputError(std::string(name) + " must have shape (lines, pixels, 3) = (" +
                       std::to_string(nl) + ", " + std::to_string(np_) + ", 3)");
  };
  check_vectors(wi, "wi");
  check_vectors(ws, "ws");
  if (material.ndim() != 2 || static_cast<std::size_t>(material.shape(0)) != nl ||
      static_cast<std::size_t>(material.shape(1)) != np_)
    throw InputError("material must have shape (lines, pixels) = (" + std::to_string(nl) + ", " +
                     std::to_string(np_) + ")");
  const std::vector<py::ssize_t> shape3 = {radiance.shape(0), radiance.shape(1), radiance.shape(2)};
  const std::vector<py::ssize_t> shape2 = {radiance.shape(0), radiance.shape(1)};
  py::array_t<float> emission(shape3), temperature(shape3), glint(shape3), delta(shape3);
  py::array_t<std::uint32_t> flags(shape2);
  const float* rad = radiance.data();
  const double *pwi = wi.data(), *pws = ws.data();
  const std::uint32_t* mat = material.data();
  float *pe = emission.mutable_data(), *pt = temperature.mutable_data(), *pg = glint.mutable_data(),
        *pd = delta.mutable_data();
  std::uint32_t* pf = flags.mutable_data();
  const rt::Corrector& corrector = *t.corrector;
  {
    py::gil_scoped_release release;
    for (std::size_t p = 0; p < nl * np_; ++p) {
      const std::size_t o = p * nb;
      const rt::PixelGeometry g = rt::prepare_geometry(&pwi[3 * p], &pws[3 * p]);
      const rt::PixelOutputs outs{std::span<float>(&pe[o], nb), std::span<float>(&pt[o], nb),
                                  std::span<float>(&pg[o], nb), std::span<float>(&pd[o], nb)};
      pf[p] = corrector.correct_pixel(std::span<const float>(&rad[o], nb), g, mat[p], outs);
    }
  }
  return py::dict("emission"_a = emission, "temperature_K"_a = temperature, "glint"_a = glint,
                  "lambertian_delta_K"_a = delta, "flags"_a = flags);
}

// ---------------------------------------------------------------------------------------------
// Flight inputs: cubes, navigation, geometry from navigation

py::dict read_cube(const std::string& path, std::size_t first, std::optional<std::size_t> count) {
  auto cube = std::make_unique<host::CubeReader>(path);
  const std::size_t nl = cube->lines(), ns = cube->samples(), nb = cube->bands();
  if (first > nl)
    throw InputError(path + ": first line " + std::to_string(first) + " is beyond the cube's " +
                     std::to_string(nl) + " lines");
  const std::size_t n = count ? std::min(*count, nl - first) : nl - first;
  py::array_t<float> out(std::vector<py::ssize_t>{
      static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(ns), static_cast<py::ssize_t>(nb)});
  float* o = out.mutable_data();
  std::size_t saturated = 0;
  {
    py::gil_scoped_release release;
    saturated = cube->read_lines(first, n, std::span<float>(o, n * ns * nb));
  }
  const host::EnviHeader& h = cube->header();
  return py::dict("radiance"_a = out, "wavelength_um"_a = vector_array(h.wavelength_um),
                  "fwhm_um"_a = vector_array(h.fwhm_um), "samples"_a = ns, "lines"_a = nl,
                  "bands"_a = nb, "first_line"_a = first, "saturated_samples"_a = saturated,
                  "data_path"_a = cube->data_path(), "counts"_a = cube->is_counts());
}

// Navigation of every cube line (host::read_line_nav): a dict of per-line arrays.
py::dict read_nav(const std::string& nav_path, const std::string& cube_path) {
  host::CubeReader cube(cube_path);
  const std::vector<host::LineNav> nav =
      host::read_line_nav(nav_path, cube.lines(), cube.header(), cube.data_path());
  const auto n = static_cast<py::ssize_t>(nav.size());
  py::array_t<double> t(n), lat(n), lon(n), h(n), roll(n), pitch(n), yaw(n);
  py::array_t<bool> locked(n), stale(n);
  for (std::size_t i = 0; i < nav.size(); ++i) {
    t.mutable_data()[i] = nav[i].t_utc_s;
    lat.mutable_data()[i] = nav[i].lat_deg;
    lon.mutable_data()[i] = nav[i].lon_deg;
    h.mutable_data()[i] = nav[i].height_m;
    roll.mutable_data()[i] = nav[i].roll_deg;
    pitch.mutable_data()[i] = nav[i].pitch_deg;
    yaw.mutable_data()[i] = nav[i].yaw_deg;
    locked.mutable_data()[i] = nav[i].time_locked;
    stale.mutable_data()[i] = nav[i].nav_stale;
  }
  return py::dict("t_utc_s"_a = t, "lat_deg"_a = lat, "lon_deg"_a = lon, "height_m"_a = h,
                  "roll_deg"_a = roll, "pitch_deg"_a = pitch, "yaw_deg"_a = yaw,
                  "time_locked"_a = locked, "nav_stale"_a = stale);
}

fw::SensorModelConfig sensor_config(std::uint32_t pixels, double fov_deg, double boresight_roll_deg,
                                    double boresight_pitch_deg, double boresight_yaw_deg,
                                    bool flip_across_track, double slope_deg, double aspect_deg) {
  fw::SensorModelConfig s;
  s.pixels = pixels;
  s.fov_deg = fov_deg;
  s.boresight_roll_deg = boresight_roll_deg;
  s.boresight_pitch_deg = boresight_pitch_deg;
  s.boresight_yaw_deg = boresight_yaw_deg;
  s.flip_across_track = flip_across_track;
  s.slope_deg = slope_deg;
  s.aspect_deg = aspect_deg;
  return s;
}

// w_i and w_s of every pixel of every line from navigation (host::NavGeometry, the firmware's
// sensor model and ephemeris): (lines, pixels, 3) each.
py::tuple nav_geometry(const py::dict& nav, std::uint32_t pixels, double fov_deg,
                       double boresight_roll_deg, double boresight_pitch_deg,
                       double boresight_yaw_deg, bool flip_across_track, double slope_deg,
                       double aspect_deg, double delta_t_s, const py::object& normals_enu) {
  const Columns c =
      broadcast_columns({nav["t_utc_s"], nav["lat_deg"], nav["lon_deg"], nav["height_m"],
                         nav["roll_deg"], nav["pitch_deg"], nav["yaw_deg"]});
  if (c.shape.size() != 1) throw InputError("navigation arrays must be one-dimensional (lines)");
  const std::size_t nl = c.size, ns = pixels;
  std::optional<DArray> normals;
  if (!normals_enu.is_none()) {
    normals = normals_enu.cast<DArray>();
    if (normals->ndim() != 3 || static_cast<std::size_t>(normals->shape(0)) != nl ||
        static_cast<std::size_t>(normals->shape(1)) != ns || normals->shape(2) != 3)
      throw InputError("normals_enu must have shape (lines, pixels, 3)");
  }
  std::unique_ptr<host::NavGeometry> geometry;
  try {
    geometry = std::make_unique<host::NavGeometry>(
        sensor_config(pixels, fov_deg, boresight_roll_deg, boresight_pitch_deg, boresight_yaw_deg,
                      flip_across_track, slope_deg, aspect_deg),
        delta_t_s);
  } catch (const std::invalid_argument& e) { throw InputError(e.what()); }
  const std::vector<py::ssize_t> shape = {static_cast<py::ssize_t>(nl),
                                          static_cast<py::ssize_t>(ns), 3};
  py::array_t<double> wi(shape), ws(shape);
  double *pwi = wi.mutable_data(), *pws = ws.mutable_data();
  const double* pn = normals ? normals->data() : nullptr;
  {
    py::gil_scoped_release release;
    for (std::size_t l = 0; l < nl; ++l) {
      host::LineNav n;
      n.t_utc_s = c.data(0)[l];
      n.lat_deg = c.data(1)[l];
      n.lon_deg = c.data(2)[l];
      n.height_m = c.data(3)[l];
      n.roll_deg = c.data(4)[l];
      n.pitch_deg = c.data(5)[l];
      n.yaw_deg = c.data(6)[l];
      geometry->line(n, pn ? pn + 3 * ns * l : nullptr, pwi + 3 * ns * l, pws + 3 * ns * l);
    }
  }
  return py::make_tuple(wi, ws);
}

// ---------------------------------------------------------------------------------------------
// Replay of a whole flight line (host::replay, what `brdf replay` runs)

host::Interleave interleave_from_name(const std::string& s) {
  if (s == "bil") return host::Interleave::kBil;
  if (s == "bip") return host::Interleave::kBip;
  if (s == "bsq") return host::Interleave::kBsq;
  throw InputError("interleave must be bil, bip or bsq, not '" + s + "'");
}

py::dict replay_stats_dict(const host::ReplayStats& s) {
  return py::dict(
      "lines"_a = s.lines, "samples"_a = s.samples, "bands"_a = s.bands, "pixels"_a = s.pixels,
      "masked_pixels"_a = s.masked_pixels, "invalid_input_pixels"_a = s.invalid_input_pixels,
      "saturated_pixels"_a = s.saturated_pixels,
      "outside_domain_pixels"_a = s.outside_domain_pixels,
      "nonphysical_pixels"_a = s.nonphysical_pixels, "glint_pixels"_a = s.glint_pixels,
      "saturated_samples"_a = s.saturated_samples,
      "flag_counts"_a = std::vector<std::uint64_t>(s.flag_counts.begin(), s.flag_counts.end()),
      "first_invalid"_a = s.first_invalid, "seconds_total"_a = s.seconds_total,
      "seconds_kernel"_a = s.seconds_kernel, "seconds_read"_a = s.seconds_read,
      "seconds_write"_a = s.seconds_write, "kernel_samples_per_s"_a = s.kernel_samples_per_s,
      "total_samples_per_s"_a = s.total_samples_per_s, "threads"_a = s.threads,
      "products"_a = s.products, "pictures"_a = s.pictures, "material_note"_a = s.material_note,
      "material_names"_a = s.material_names, "spectrum_pixels"_a = s.spectrum_pixels,
      "warnings"_a = s.warnings, "summary"_a = host::format_replay_summary(s));
}

host::ReplayInputs replay_inputs(const py::dict& d) {
  host::ReplayInputs in;
  auto str = [&](const char* key, std::string& out) {
    if (d.contains(key) && !d[key].is_none()) out = py::str(d[key]).cast<std::string>();
  };
  auto num = [&](const char* key, double& out) {
    if (d.contains(key) && !d[key].is_none()) out = d[key].cast<double>();
  };
  str("cube", in.cube);
  str("lut", in.lut);
  str("nav", in.nav);
  str("geometry", in.geometry);
  str("normals", in.normals);
  str("materials", in.materials);
  str("material", in.material);
  str("calibration", in.calibration);
  num("fov_deg", in.sensor.fov_deg);
  num("boresight_roll_deg", in.sensor.boresight_roll_deg);
  num("boresight_pitch_deg", in.sensor.boresight_pitch_deg);
  num("boresight_yaw_deg", in.sensor.boresight_yaw_deg);
  num("slope_deg", in.sensor.slope_deg);
  num("aspect_deg", in.sensor.aspect_deg);
  num("delta_t_s", in.delta_t_s);
  if (d.contains("flip_across_track") && !d["flip_across_track"].is_none())
    in.sensor.flip_across_track = d["flip_across_track"].cast<bool>();
  if (in.cube.empty()) throw InputError("replay: no cube given");
  if (in.lut.empty()) throw InputError("replay: no lut given");
  return in;
}

py::dict run_replay(const py::dict& inputs, const std::string& out_dir, const std::string& prefix,
                    const std::string& interleave, bool geotiff, std::size_t block_lines,
                    unsigned threads, std::size_t max_lines, bool pictures, bool progress) {
  const host::ReplayInputs in = replay_inputs(inputs);
  host::ReplayOptions opt;
  opt.out_dir = out_dir;
  opt.prefix = prefix;
  opt.interleave = interleave_from_name(interleave);
  opt.format = geotiff ? host::RasterFormat::kGeoTiff : host::RasterFormat::kEnvi;
  opt.block_lines = block_lines;
  opt.threads = threads;
  opt.max_lines = max_lines;
  opt.pictures = pictures;
  opt.progress = progress;
  host::ReplayStats stats;
  {
    py::gil_scoped_release release;
    stats = host::replay(in, opt);
  }
  return replay_stats_dict(stats);
}

// ---------------------------------------------------------------------------------------------
// Validation of a whole flight line (host::validate, what `brdf validate` runs)

py::dict validation_dict(const host::ValidationResult& v) {
  py::list bands, worst;
  for (const auto& b : v.bands)
    bands.append(py::dict("center_um"_a = b.center_um, "worst_K"_a = b.worst_K,
                          "rms_K"_a = b.rms_K(), "worst_rel_radiance"_a = b.worst_rel_radiance,
                          "n"_a = b.n));
  for (const auto& w : v.worst)
    worst.append(py::dict("line"_a = w.line, "sample"_a = w.sample, "band"_a = w.band,
                          "material"_a = w.material, "theta_i_deg"_a = w.theta_i_deg,
                          "theta_s_deg"_a = w.theta_s_deg, "dphi_deg"_a = w.dphi_deg,
                          "radiance"_a = w.radiance, "T_reference_K"_a = w.T_reference_K,
                          "T_kernel_K"_a = w.T_kernel_K, "error_K"_a = w.error_K));
  return py::dict("bands"_a = bands, "worst_bt_K"_a = v.worst_bt_K, "rms_bt_K"_a = v.rms_bt_K,
                  "worst_rel_radiance"_a = v.worst_rel_radiance, "worst_glint"_a = v.worst_glint,
                  "worst_lambertian_K"_a = v.worst_lambertian_K, "compared"_a = v.compared,
                  "not_compared"_a = v.not_compared, "refused"_a = v.refused,
                  "spurious"_a = v.spurious, "worst"_a = worst, "budget_bt_K"_a = v.budget_bt_K,
                  "budget_relative_radiance"_a = v.budget_relative_radiance, "passed"_a = v.passed,
                  "reference_seconds"_a = v.reference_seconds,
                  "reference_samples_per_s"_a = v.reference_samples_per_s,
                  "reference_setup_seconds"_a = v.reference_setup_seconds,
                  "reference_rho_error"_a = v.reference_rho_error,
                  "reference_rho_nodes"_a = v.reference_rho_nodes, "scene"_a = v.scene,
                  "error_map"_a = v.error_map, "summary"_a = host::format_validation_summary(v));
}

py::dict run_validate(const py::dict& inputs, const std::string& out_dir, const std::string& prefix,
                      const std::string& interleave, std::size_t block_lines, unsigned threads,
                      std::size_t max_lines, bool pictures, bool progress, const std::string& scene,
                      double rho_tolerance, std::size_t worst_pixels, bool error_map) {
  const host::ReplayInputs in = replay_inputs(inputs);
  host::ReplayOptions opt;
  opt.out_dir = out_dir;
  opt.prefix = prefix;
  opt.interleave = interleave_from_name(interleave);
  opt.block_lines = block_lines;
  opt.threads = threads;
  opt.max_lines = max_lines;
  opt.pictures = pictures;
  opt.progress = progress;
  opt.label = "validate";
  host::ValidationOptions vopt;
  vopt.scene = scene;
  vopt.rho_tolerance = rho_tolerance;
  vopt.worst_pixels = worst_pixels;
  vopt.error_map = error_map;
  host::ReplayStats stats;
  host::ValidationResult result;
  {
    py::gil_scoped_release release;
    result = host::validate(in, opt, vopt, &stats);
  }
  return py::dict("replay"_a = replay_stats_dict(stats), "validation"_a = validation_dict(result));
}

// ---------------------------------------------------------------------------------------------
// Registration, one function per part of the module

// catalogue() and model_names().
void register_catalogue(py::module_& m) {
  m.def(
      "catalogue",
      [] {
        py::list out;
        for (const auto& e : phys::model_catalogue()) out.append(info_dict(e.info));
        return out;
      },
      "Every model of the catalogue: name, seed equation, parameters (units, default, range).");
  m.def(
      "model_names",
      [] {
        py::list out;
        for (const auto& e : phys::model_catalogue()) out.append(e.info.name);
        return out;
      },
      "Names of the catalogue's models, in --help order.");
}

// The Model class: construction, f_r, DHR/HDR.
void register_model(py::module_& m) {
  py::class_<Model>(m, "Model", "An immutable BRDF model (f_r in 1/sr).")
      .def(py::init(&model_from_arguments), "name"_a,
           "Model(name, **keys): the keys of a model file (numbers are parameters, strings\n"
           "options, booleans flags, nk_file a refractiveindex.info YAML file).")
      .def_static("load", &model_from_file, "path"_a,
                  "A model file (TOML, spectral laws included), as `brdf eval --model` reads it.")
      .def_static("from_toml", &model_from_toml, "text"_a, "base_dir"_a = ".",
                  "source"_a = "<string>", "A model file's text; nk_file relative to base_dir.")
      .def_property_readonly("name", [](const Model& x) { return x.impl->info().name; })
      .def_property_readonly("info", [](const Model& x) { return info_dict(x.impl->info()); })
      .def_property_readonly("source", [](const Model& x) { return x.source; })
      .def("eval", &model_eval, "wavelength_um"_a, "theta_i_deg"_a, "phi_i_deg"_a, "theta_s_deg"_a,
           "phi_s_deg"_a,
           "f_r (1/sr) at every element of the broadcast inputs; NaN where theta >= 90 deg.")
      .def(
          "dhr",
          [](const Model& x, py::object w, py::object th, py::object ph, double rel_tol,
             bool full) { return model_reflectance(x, false, w, th, ph, rel_tol, full); },
          "wavelength_um"_a, "theta_i_deg"_a, "phi_i_deg"_a = 0.0, "rel_tol"_a = 1e-9,
          "full"_a = false,
          "Directional-hemispherical reflectance (eq 28) at every element; full=True also\n"
          "returns error_estimate, evaluations and converged.")
      .def(
          "hdr",
          [](const Model& x, py::object w, py::object th, py::object ph, double rel_tol,
             bool full) { return model_reflectance(x, true, w, th, ph, rel_tol, full); },
          "wavelength_um"_a, "theta_s_deg"_a, "phi_s_deg"_a = 0.0, "rel_tol"_a = 1e-9,
          "full"_a = false, "Hemispherical-directional reflectance (eqs 1, 29).")
      .def(
          "lobe_width_rad",
          [](const Model& x, double w, double theta_i_rad) {
            return x.impl->lobe_width_rad(w, theta_i_rad);
          },
          "wavelength_um"_a, "theta_i_rad"_a)
      .def("__repr__", [](const Model& x) {
        return "<brdf_lwir.Model " + x.impl->info().name +
               (x.source.empty() ? std::string() : " from " + x.source) + ">";
      });
}

// FitResult and _fit (brdf_lwir.fit wraps it).
void register_fit(py::module_& m) {
  py::class_<FitOutcome, std::shared_ptr<FitOutcome>>(m, "FitResult",
                                                      "The result of brdf_lwir.fit.")
      .def_property_readonly(
          "toml", [](const FitOutcome& f) { return brdf::fit::fit_toml_for(f, ""); },
          "The fitted model file with its [fit] statistics (nk_file as an absolute path).")
      .def(
          "write",
          [](const FitOutcome& f, const std::string& path) { brdf::fit::write_fit_toml(f, path); },
          "path"_a, "Writes the fitted TOML (nk_file relative to it), as `brdf fit --out`.")
      .def_property_readonly(
          "report", [](const FitOutcome& f) { return brdf::fit::format_fit_report(f.result); })
      .def_property_readonly(
          "model",
          [](const FitOutcome& f) {
            return Model{std::shared_ptr<const phys::BrdfModel>(brdf::fit::fitted_model(f.result)),
                         ""};
          })
      .def_property_readonly(
          "coefficients",
          [](const FitOutcome& f) {
            py::list out;
            for (const auto& c : f.result.coefficients)
              out.append(py::dict("parameter"_a = c.parameter, "name"_a = c.name,
                                  "value"_a = c.value, "sigma"_a = c.sigma, "fixed"_a = c.fixed,
                                  "unconstrained"_a = c.unconstrained, "at_bound"_a = c.at_bound));
            return out;
          })
      .def_property_readonly("total",
                             [](const FitOutcome& f) { return stats_dict(f.result.total); })
      .def_property_readonly("by_wavelength",
                             [](const FitOutcome& f) {
                               py::list out;
                               for (const auto& s : f.result.by_wavelength)
                                 out.append(stats_dict(s));
                               return out;
                             })
      .def_property_readonly("by_theta_i",
                             [](const FitOutcome& f) {
                               py::list out;
                               for (const auto& s : f.result.by_theta_i) out.append(stats_dict(s));
                               return out;
                             })
      .def_property_readonly("cost", [](const FitOutcome& f) { return f.result.cost; })
      .def_property_readonly("chi2_reduced",
                             [](const FitOutcome& f) { return f.result.chi2_reduced; })
      .def_property_readonly("n_points", [](const FitOutcome& f) { return f.result.n_points; })
      .def_property_readonly("n_free", [](const FitOutcome& f) { return f.result.n_free; })
      .def_property_readonly("best_start", [](const FitOutcome& f) { return f.result.best_start; })
      .def_property_readonly("start_costs",
                             [](const FitOutcome& f) { return f.result.start_costs; })
      .def_property_readonly("iterations", [](const FitOutcome& f) { return f.result.iterations; })
      .def_property_readonly("termination",
                             [](const FitOutcome& f) { return f.result.termination; })
      .def_property_readonly("converged", [](const FitOutcome& f) { return f.result.converged; })
      .def_property_readonly(
          "fitted_brdf", [](const FitOutcome& f) { return vector_array(f.result.fitted_brdf); });

  m.def("_fit", &run_fit, "data_path"_a, "columns"_a, "model"_a, "metric"_a, "loss"_a,
        "loss_scale"_a, "use_sigma"_a, "seed"_a, "starts"_a, "max_iterations"_a, "fix"_a, "free"_a,
        "start"_a, "bounds"_a, "law"_a, "drop_bad"_a, "min_brdf_per_sr"_a,
        "exclude_specular_deg"_a = 0.0);
}

// bake().
void register_bake(py::module_& m) {
  m.def("bake", &run_bake, "scene"_a, "out"_a, py::kw_only(), "max_rank"_a = 12u, "seed"_a = 1u,
        "check_theta_s"_a = 10, "check_geometries"_a = 24, "check_temperatures"_a = 3,
        "quiet"_a = true,
        "Bakes a scene's correction tables into `out` (.lut), as `brdf bake`; returns the\n"
        "decisions, the achieved errors and the report. Progress on stderr unless quiet.");
}

// The Table class and its kernel entry.
void register_table(py::module_& m) {
  py::class_<Table, std::shared_ptr<Table>>(m, "Table", "A loaded, validated correction table.")
      .def_static("load", &load_table, "path"_a)
      .def_property_readonly("path", [](const Table& t) { return t.path; })
      .def_property_readonly("bands", [](const Table& t) { return t.table.bands(); })
      .def_property_readonly("center_um",
                             [](const Table& t) { return vector_array(t.table.center_um); })
      .def_property_readonly("fwhm_um",
                             [](const Table& t) { return vector_array(t.table.fwhm_um); })
      .def_property_readonly("materials",
                             [](const Table& t) {
                               std::vector<std::string> names;
                               for (const auto& x : t.table.materials) names.push_back(x.name);
                               return names;
                             })
      .def_property_readonly("theta_i_range_deg",
                             [](const Table& t) {
                               return py::make_tuple(t.table.theta_i_lo * brdf::phys::kRadToDeg,
                                                     t.table.theta_i_hi * brdf::phys::kRadToDeg);
                             })
      .def_property_readonly("theta_s_range_deg",
                             [](const Table& t) {
                               return py::make_tuple(t.table.theta_s_lo * brdf::phys::kRadToDeg,
                                                     t.table.theta_s_hi * brdf::phys::kRadToDeg);
                             })
      .def_property_readonly("glint_threshold",
                             [](const Table& t) { return t.table.glint_threshold; })
      .def("material_index", &material_index, "material"_a,
           "Index of a material given by name (or an index, returned as is).")
      .def("_correct_bip", &correct_bip, "radiance"_a, "wi"_a, "ws"_a, "material"_a)
      .def("__repr__", [](const Table& t) {
        return "<brdf_lwir.Table " + t.path + ": " + std::to_string(t.table.bands()) + " bands, " +
               std::to_string(t.table.materials.size()) + " materials>";
      });
}

// Cubes, navigation, replay and validation of flight lines.
void register_flight_lines(py::module_& m) {
  m.def("read_cube", &read_cube, "path"_a, "first_line"_a = 0, "count"_a = py::none(),
        "Lines of a recorded cube as radiance (lines, pixels, bands) float32, through the\n"
        "replay's reader (GDAL; counts converted with the header's gain/offset).");
  m.def("read_nav", &read_nav, "nav"_a, "cube"_a,
        "Navigation of every line of a cube, as the replay reads it (host/flight_inputs.h).");
  m.def("nav_geometry", &nav_geometry, "nav"_a, "pixels"_a, py::kw_only(), "fov_deg"_a = 40.0,
        "boresight_roll_deg"_a = 0.0, "boresight_pitch_deg"_a = 0.0, "boresight_yaw_deg"_a = 0.0,
        "flip_across_track"_a = false, "slope_deg"_a = 0.0, "aspect_deg"_a = 0.0,
        "delta_t_s"_a = -1.0, "normals_enu"_a = py::none(),
        "(w_i, w_s) of every pixel, (lines, pixels, 3) each, from navigation: the firmware's\n"
        "sensor model and solar ephemeris, as the replay computes them.");
  m.def("_replay", &run_replay, "inputs"_a, "out_dir"_a, "prefix"_a, "interleave"_a, "geotiff"_a,
        "block_lines"_a, "threads"_a, "max_lines"_a, "pictures"_a, "progress"_a);
  m.def("_validate", &run_validate, "inputs"_a, "out_dir"_a, "prefix"_a, "interleave"_a,
        "block_lines"_a, "threads"_a, "max_lines"_a, "pictures"_a, "progress"_a, "scene"_a,
        "rho_tolerance"_a, "worst_pixels"_a, "error_map"_a);
}

}  // namespace
}  // namespace brdf::python

PYBIND11_MODULE(_brdf, m) {
  using namespace brdf::python;
  m.doc() = "Spectral BRDF correction for airborne LWIR hyperspectral sensing (native part).";

  py::register_exception<brdf::phys::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<brdf::lut::FormatError>(m, "FormatError", PyExc_ValueError);

  register_catalogue(m);
  register_model(m);
  register_fit(m);
  register_bake(m);
  register_table(m);
  register_flight_lines(m);
}
