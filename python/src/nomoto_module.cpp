// nomoto's Python extension (nanobind): the library's own functions, nothing
// reimplemented. Series cross as dicts of numpy arrays keyed by the CSV's
// column names (python/nomoto/__init__.py makes DataFrames of them); results
// as the JSON the CLI writes (report/json.hpp), so that a key in Python is
// the key in the CLI's --json. Long calls release the GIL; a bad input's
// std::invalid_argument (or a file's error) becomes ValueError with the
// library's message, the CLI's.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/map.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "nomoto/ident/compare.hpp"
#include "nomoto/io/csv.hpp"
#include "nomoto/io/model_file.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/lcm/log.hpp"
#include "nomoto/pilot/law_spec.hpp"
#include "nomoto/analysis/stability.hpp"
#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/report/diagnosis_json.hpp"
#include "nomoto/report/diagnosis_report.hpp"
#include "nomoto/report/json.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/keeping.hpp"
#include "nomoto/sim/sensors.hpp"

namespace nb = nanobind;
using namespace nomoto;

namespace {

using Columns = std::map<std::string, nb::ndarray<nb::numpy, double, nb::ndim<1>>>;

/// A copy of v owned by a numpy array.
nb::ndarray<nb::numpy, double, nb::ndim<1>> array_of(const std::vector<double>& v) {
  auto* data = new std::vector<double>(v);
  nb::capsule owner(data, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
  return nb::ndarray<nb::numpy, double, nb::ndim<1>>(data->data(), {data->size()}, owner);
}

/// The series' columns, named and ordered as the CSV's (to_csv); a column
/// the series does not hold is left out.
Columns columns_of(const TimeSeries& ts) {
  Columns c;
  c.emplace("t_s", array_of(ts.t_s));
  if (ts.has_rudder_cmd()) c.emplace("rudder_cmd_deg", array_of(ts.rudder_cmd_deg));
  if (ts.has_rudder()) c.emplace("rudder_deg", array_of(ts.rudder_deg));
  c.emplace("heading_deg", array_of(ts.heading_deg));
  if (ts.has_yaw_rate()) c.emplace("yaw_rate_degps", array_of(ts.yaw_rate_degps));
  if (ts.has_speed()) c.emplace("speed_mps", array_of(ts.speed_mps));
  if (ts.has_disturbance()) {
    c.emplace("disturbance_deg", array_of(ts.disturbance_deg));
    c.emplace("disturbance_wave_deg", array_of(ts.disturbance_wave_deg));
    c.emplace("disturbance_wind_deg", array_of(ts.disturbance_wind_deg));
  }
  return c;
}

/// A series from columns keyed as the CSV's (t_s and heading_deg needed),
/// checked as the CSV reader checks a file, by way of its text: the same
/// rules and messages (a missing column, a time that does not increase).
TimeSeries series_of(const std::map<std::string, std::vector<double>>& cols, const std::string& name) {
  TimeSeries ts;
  for (const char* need : {"t_s", "heading_deg"})
    if (!cols.count(need)) throw std::invalid_argument(name + ": no column '" + std::string(need) + "'");
  const size_t n = cols.at("t_s").size();
  for (const auto& [k, v] : cols)
    if (v.size() != n)
      throw std::invalid_argument(name + ": column '" + k + "' has " + std::to_string(v.size()) + " rows, t_s " +
                                  std::to_string(n));
  auto put = [&](const char* key, std::vector<double>* out) {
    const auto it = cols.find(key);
    if (it != cols.end()) *out = it->second;
  };
  put("t_s", &ts.t_s);
  put("rudder_cmd_deg", &ts.rudder_cmd_deg);
  put("rudder_deg", &ts.rudder_deg);
  put("heading_deg", &ts.heading_deg);
  put("yaw_rate_degps", &ts.yaw_rate_degps);
  put("speed_mps", &ts.speed_mps);
  put("disturbance_deg", &ts.disturbance_deg);
  put("disturbance_wave_deg", &ts.disturbance_wave_deg);
  put("disturbance_wind_deg", &ts.disturbance_wind_deg);
  // the CSV reader's checks (the series keeps the caller's full precision;
  // its six-decimal text only carries the checks)
  (void)parse_csv(to_csv(ts), name);
  ts.source = name;
  return ts;
}

/// A law by name with its options (checked by make()).
LawSpec law_spec(const std::string& law, const std::map<std::string, double>& values) {
  LawSpec spec;
  spec.law = law;
  spec.values = values;
  return spec;
}

/// The run's columns, its integrator's name, steps and re-initialisations.
using RunOutput = std::tuple<Columns, std::string, long, long>;

RunOutput run(const Ship& ship, const std::string& law, const std::map<std::string, double>& values, double dt,
              double duration, double heading0, double setpoint, double heading_noise, double yaw_rate_noise,
              bool compass, unsigned seed) {
  const LoopOptions o = loop_options(dt, duration, heading0, setpoint);
  const LawSpec spec = law_spec(law, values);
  LoopResult r;
  {
    nb::gil_scoped_release unlocked;
    const auto l = spec.make();
    r = run_law(ship, *l, o);
    // the CLI's instrument noise on the written series (run --heading-noise ...)
    std::mt19937 gen(seed);
    add_instrument_noise(r.series, {heading_noise, yaw_rate_noise, compass}, gen);
  }
  return {columns_of(r.series), r.stats.integrator, r.stats.steps, r.stats.reinits};
}

/// A diagnosis and the campaign it was made of (for its report).
struct DiagnosisHandle {
  Diagnosis d;
  std::vector<TimeSeries> files;
};

}  // namespace

NB_MODULE(_nomoto, m) {
  m.doc() = "nomoto's C++ library (the package nomoto wraps it)";
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const SolverError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::runtime_error& e) {  // (a file's error: unreadable, malformed)
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  nb::class_<Ship>(m, "Ship", "A ship: its model, parameters, gear, seaway and pilot (a ship file's contents)")
      .def("describe", &Ship::describe, "The ship in words, as the CLI prints it")
      .def_ro("name", &Ship::name)
      .def_ro("speed_mps", &Ship::speed_mps, "approach speed [m/s] (NaN: not given)")
      .def_ro("length_m", &Ship::length_m, "length [m] (NaN: not given)")
      .def_prop_ro("sea_seed", [](const Ship& s) { return s.sea.seed; }, "the seaway's seed");

  m.def(
      "load_ship",
      [](const std::string& path, const std::string& model, const std::vector<std::string>& overrides) {
        if (path.empty()) return ship_from_args(model, overrides);
        return load_ship(path, model, overrides);
      },
      nb::arg("path"), nb::arg("model") = "", nb::arg("overrides") = std::vector<std::string>{},
      "A ship from a ship file (path; empty: from model and overrides alone), as --ship, --model and --param do");

  m.def("run", &run, nb::arg("ship"), nb::arg("law"), nb::arg("values"), nb::arg("dt"), nb::arg("duration"),
        nb::arg("heading0"), nb::arg("setpoint"), nb::arg("heading_noise"), nb::arg("yaw_rate_noise"),
        nb::arg("compass"), nb::arg("seed"), "The in-process closed loop (nomoto run)");

  m.def(
      "read",
      [](const std::string& path) {
        TimeSeries ts;
        {
          nb::gil_scoped_release unlocked;
          ts = read_series(path);
        }
        return columns_of(ts);
      },
      nb::arg("path"), "A CSV, an LCM log or an NMEA 0183 log, as the analysis verbs read it");

  m.def(
      "convert",
      [](const std::string& path) {
        std::vector<TimeSeries> runs;
        {
          nb::gil_scoped_release unlocked;
          if (is_lcm_log(path)) {
            for (auto& r : read_lcm_runs(path)) runs.push_back(std::move(r.series));
          } else {
            runs.push_back(read_series(path));
          }
        }
        std::vector<Columns> out;
        for (const auto& ts : runs) out.push_back(columns_of(ts));
        return out;
      },
      nb::arg("path"), "A recording's runs, one series each (nomoto convert): an LCM log's runs, a CSV's or NMEA log's one");

  m.def(
      "fit",
      [](const std::vector<std::map<std::string, std::vector<double>>>& frames, const std::vector<std::string>& names,
         const std::string& model, const std::vector<std::string>& fixed, const std::string& shooting, double segment_s) {
        std::vector<TimeSeries> files;
        for (size_t i = 0; i < frames.size(); ++i) files.push_back(series_of(frames[i], names.at(i)));
        FitOptions o;
        o.fixed = fixed;
        o.segment_s = segment_s;
        if (shooting == "single") o.shooting = Shooting::kSingle;
        else if (shooting == "multiple") o.shooting = Shooting::kMultiple;
        else if (shooting != "auto") throw std::invalid_argument("shooting '" + shooting + "': auto, single or multiple");
        FitResult r;
        {
          nb::gil_scoped_release unlocked;
          r = fit_model(files, model, o);
        }
        return to_json(r).dump();
      },
      nb::arg("frames"), nb::arg("names"), nb::arg("model"), nb::arg("fixed"), nb::arg("shooting"), nb::arg("segment_s"),
      "An output-error fit (nomoto fit); the result as the CLI's JSON");

  m.def(
      "compare",
      [](const std::string& model_path, const std::vector<std::map<std::string, std::vector<double>>>& frames,
         const std::vector<std::string>& names) {
        const FittedModel fm = load_fitted_model(model_path);
        std::vector<TimeSeries> files;
        for (size_t i = 0; i < frames.size(); ++i) files.push_back(series_of(frames[i], names.at(i)));
        Comparison c;
        {
          nb::gil_scoped_release unlocked;
          c = compare_model(files, fm.spec, fm.params, fm.per_file);
        }
        if (!c.ok) throw std::runtime_error(model_path + " on these files: " + c.note);
        nlohmann::json j = to_json(c);
        j["source"] = to_json(fm, model_path);
        return j.dump();
      },
      nb::arg("model"), nb::arg("frames"), nb::arg("names"),
      "A fitted model (fit or diagnosis JSON, or a ship file) against recordings, parameters fixed (nomoto compare)");

  m.def(
      "zigzag",
      [](const std::map<std::string, std::vector<double>>& frame, const std::string& name, double length_m,
         double speed_mps) {
        const TimeSeries ts = series_of(frame, name);
        return to_json(analyse_zigzag(ts), name, length_m, speed_mps).dump();
      },
      nb::arg("frame"), nb::arg("name"), nb::arg("length_m"), nb::arg("speed_mps"),
      "The zigzag analysis (nomoto zigzag, Nomoto eqs. 10-15); the CLI's JSON");

  nb::class_<DiagnosisHandle>(m, "Diagnosis", "A diagnosis (nomoto diagnose)")
      .def("json", [](const DiagnosisHandle& h) { return to_json(h.d).dump(); }, "the CLI's diagnosis.json")
      .def("summary", [](const DiagnosisHandle& h, double L, double U) { return summary_text(h.d, L, U); },
           nb::arg("length_m"), nb::arg("speed_mps"), "the CLI's text summary")
      .def(
          "write_report",
          [](const DiagnosisHandle& h, const std::string& dir, double L, double U) {
            return write_report(h.d, h.files, dir, L, U);
          },
          nb::arg("dir"), nb::arg("length_m"), nb::arg("speed_mps"), "DIR/report.html and its plots; the page's path");
  m.def(
      "diagnose",
      [](const std::vector<std::map<std::string, std::vector<double>>>& frames, const std::vector<std::string>& names,
         const std::string& base, const std::vector<std::string>& effects, int branches, bool in_sample) {
        auto h = std::make_unique<DiagnosisHandle>();
        for (size_t i = 0; i < frames.size(); ++i) h->files.push_back(series_of(frames[i], names.at(i)));
        check_campaign(h->files);
        if (h->files.size() < 2 && !in_sample)
          throw std::invalid_argument(
              "one recording: no manoeuvre can be held out, so the validation the rule judges on is impossible; give "
              "two or more manoeuvres, or in_sample=True to judge this one on the fit's own error");
        DiagnoseOptions o;
        o.base = base;
        o.effects = effects;
        o.max_branches = branches;
        {
          nb::gil_scoped_release unlocked;
          h->d = diagnose(h->files, o);
        }
        return h;
      },
      nb::arg("frames"), nb::arg("names"), nb::arg("base"), nb::arg("effects"), nb::arg("branches"), nb::arg("in_sample"),
      "The model ladder and the residual analysis (nomoto diagnose)");

  m.def(
      "stability",
      [](const Ship& ship, const std::string& law, const std::map<std::string, double>& values, double dt,
         double offset_deg, double duration_s) {
        const LawSpec spec = law_spec(law, values);
        const auto l = spec.make();
        StabilityReport r;
        {
          nb::gil_scoped_release unlocked;
          r = analyse_stability(ship, *l, dt, offset_deg, duration_s);
        }
        return to_json(r, spec.describe()).dump();
      },
      nb::arg("ship"), nb::arg("law"), nb::arg("values"), nb::arg("dt"), nb::arg("offset_deg"), nb::arg("duration_s"),
      "The loop's self-excited oscillations, predicted and simulated (nomoto stability); the CLI's JSON");

  m.def(
      "keep_run",
      [](const Ship& ship, const std::string& law, const std::map<std::string, double>& values, double duration,
         double dt, double setpoint, double skip) {
        const LoopOptions o = loop_options(dt, duration, setpoint, setpoint);
        const LawSpec spec = law_spec(law, values);
        KeepMetrics km;
        {
          nb::gil_scoped_release unlocked;
          const auto l = spec.make();
          km = keep_run(ship, *l, o, skip);
        }
        return to_json(km).dump();
      },
      nb::arg("ship"), nb::arg("law"), nb::arg("values"), nb::arg("duration"), nb::arg("dt"), nb::arg("setpoint"),
      nb::arg("skip"), "One run of nomoto keep: its course-keeping metrics as the CLI's JSON");
}
