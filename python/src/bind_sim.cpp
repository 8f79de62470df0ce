// The scenarios for Python: the same registry, parameter trees and driver as the CLI.
// The Python-facing API (fc.run, fc.Trace, ...) is in python/frictionctl/scenarios.py.
#include <algorithm>
#include <cmath>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "frictionctl/io/description_files.hpp"
#include "frictionctl/io/output.hpp"
#include "frictionctl/io/params_io.hpp"
#include "frictionctl/io/trace.hpp"
#include "frictionctl/sim/metrics.hpp"
#include "frictionctl/sim/loop.hpp"
#include "frictionctl/sim/scenario.hpp"
#include "frictionctl/sim/signal.hpp"
#include "frictionctl/sim/sweep.hpp"

#include <atomic>
#include <chrono>
#include <future>
#include <thread>
#include "params_binding.hpp"
#include "plant_binding.hpp"
#include "vectorize.hpp"

namespace py = pybind11;
namespace fc = frictionctl;

// bind_loop_chained.cpp
fc::RunResult run_chained_loop(const nlohmann::json& desc, const fc::py_bind::PyChained& c, const fc::RunSettings& opt,
                               fc::RunControl* control);

namespace {

nlohmann::json parse_json(const std::string& s) { return fc::io::parse_json(s); }

/// The same column order, names and numbers as the CLI's CSV, as a dict of float64 arrays.
py::dict trace_columns(const fc::io::Trace& tr) {
  py::dict cols;
  for (std::size_t j = 0; j < tr.cols(); ++j) {
    const auto& c = tr.column(j);
    py::array_t<double> a(static_cast<py::ssize_t>(c.size()));
    std::copy(c.begin(), c.end(), a.mutable_data());
    cols[py::str(tr.names()[j])] = std::move(a);
  }
  return cols;
}

std::unique_ptr<fc::Scenario> load(const std::string& name_or_desc, bool is_desc) {
  return is_desc ? fc::make_loop(parse_json(name_or_desc)) : fc::make_scenario(name_or_desc);
}

/// Python keyword overrides, as a JSON list of [key, value] (checked and converted in Python): a
/// section with a dict, or the CLI's dotted keys. Type and model changes first (they reset their
/// section's other parameters).
void apply_overrides(fc::Scenario& s, const std::string& overrides_json) {
  std::vector<std::pair<std::string, nlohmann::json>> kv;
  for (const auto& item : parse_json(overrides_json)) kv.emplace_back(item[0].get<std::string>(), item[1]);
  fc::refuse_repeated_changes(kv);
  fc::order_changes(kv);
  for (const auto& [key, value] : kv) {
    try {
      s.update(nlohmann::json{{key, value}});
    } catch (const fc::io::UnknownKey& e) {
      throw py::key_error(e.what());
    }
  }
}

/// The option keys fc.run's overrides change: "options.K..." and the members of an "options" section.
std::vector<std::string> option_override_keys(const std::string& overrides_json) {
  std::vector<std::string> keys;
  // atol_states merges state by state: each state given is a key of its own
  auto add = [&keys](const std::string& key, const nlohmann::json& v) {
    if (key == "options.atol_states" && v.is_object())
      for (auto it = v.begin(); it != v.end(); ++it) keys.push_back(key + "." + it.key());
    else
      keys.push_back(key);
  };
  for (const auto& item : parse_json(overrides_json)) {
    const std::string k = item[0].get<std::string>();
    if (k == "options" && item[1].is_object()) {
      for (auto it = item[1].begin(); it != item[1].end(); ++it) add("options." + it.key(), it.value());
    } else if (k.rfind("options.", 0) == 0) {
      add(k, item[1]);
    }
  }
  return keys;
}

fc::io::Trace trace_from(const std::vector<std::string>& names, const std::vector<py::array_t<double>>& cols) {
  if (names.size() != cols.size()) throw py::value_error("names and columns differ in number");
  fc::io::Trace tr(names);
  const std::size_t rows = cols.empty() ? 0 : static_cast<std::size_t>(cols.front().size());
  for (const auto& c : cols)
    if (static_cast<std::size_t>(c.size()) != rows) throw py::value_error("columns differ in length");
  std::vector<double> row(names.size());
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t j = 0; j < cols.size(); ++j) row[j] = cols[j].data()[i];
    tr.add_row(row.data());
  }
  return tr;
}

}  // namespace

void bind_sim(py::module_& m) {
  // A scenario's solver failure is an integration failure too: `except fc.IntegrationError` catches both.
  py::register_exception<fc::SolverFailure>(m, "SolverError", m.attr("IntegrationError"));

  m.def("_scenario_names", &fc::scenario_names);
  m.def("_parts", [] {
    py::dict d;
    d["plants"] = fc::plant_types();
    d["friction"] = fc::friction_models();
    d["controllers"] = fc::controller_types();
    d["signals"] = fc::signal_term_types();
    return d;
  });
  m.def("_preset", [](const std::string& name) { return fc::preset(name).dump(); });
  // The CLI's rule for a description file's relative table files (io/description_files.hpp).
  m.def("_description_directory", [](const std::string& path) { return fc::io::description_directory(path).string(); });
  m.def("_resolve_table_files", [](const std::string& desc, const std::string& path) {
    nlohmann::json j = parse_json(desc);
    fc::io::resolve_table_files(j, fc::io::description_directory(path));
    try {
      return j.dump();
    } catch (const nlohmann::json::type_error&) {  // a directory name that is not UTF-8, now in a table's file
      throw py::value_error("a table file beside this description would be named by a path that is not UTF-8 text, "
                            "which a JSON description cannot hold; give the table's file as an absolute UTF-8 path");
    }
  });
  m.def("_normalize", [](const std::string& desc) {
    return fc::loop_description(*fc::make_loop(parse_json(desc))).dump();
  });
  m.def("_with_values", [](const std::string& desc, const std::string& overrides) {
    auto s = fc::make_loop(parse_json(desc));
    apply_overrides(*s, overrides);
    return fc::loop_description(*s).dump();
  });
  m.def("_describe", [](const std::string& name_or_desc, bool is_desc) {
    return load(name_or_desc, is_desc)->describe().dump();
  }, py::arg("name_or_desc"), py::arg("is_desc") = false);
  m.def(
      "_run",
      [](const std::string& name_or_desc, bool is_desc, const std::string& overrides,
         const std::string& options_json, py::object progress, py::object plant) {
        auto s = load(name_or_desc, is_desc);
        apply_overrides(*s, overrides);
        const fc::RunOptions opt = fc::options_from_json(parse_json(options_json), true);
        s->validate();
        const fc::RunSettings resolved = fc::resolve_options(opt, *s);
        fc::check_option_overrides(option_override_keys(overrides), opt, resolved);
        // A "chained" plant runs with the callables of the fc.ChainedPlant given (held by `plant`
        // until the run has ended); any other plant from the description alone.
        const fc::py_bind::PyChained* chained = plant.is_none() ? nullptr : &plant.cast<const fc::py_bind::PyChained&>();
        const nlohmann::json desc = chained ? fc::loop_description(*s) : nlohmann::json();
        // The run goes on a worker thread without the GIL; this thread wakes every 0.1 s to report
        // the simulated time and to see a Ctrl-C, which stops the run at its next output row and
        // raises KeyboardInterrupt here.
        fc::RunControl control;
        auto fut = std::async(std::launch::async, [&] {
          return chained ? run_chained_loop(desc, *chained, resolved, &control) : s->run(resolved, &control);
        });
        bool interrupted = false;
        while (true) {
          std::future_status st;
          {
            py::gil_scoped_release release;
            st = fut.wait_for(std::chrono::milliseconds(100));
          }
          try {
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
            if (!progress.is_none() && !interrupted) progress(control.t.load());
          } catch (py::error_already_set& e) {
            control.cancel = true;
            if (!e.matches(PyExc_KeyboardInterrupt)) {  // another error (a signal handler's, the callback's)
              py::gil_scoped_release release;           // wins once the run has stopped
              fut.wait();
              throw;
            }
            interrupted = true;
          }
          if (st == std::future_status::ready) break;
        }
        fc::RunResult res;
        try {
          py::gil_scoped_release release;
          res = fut.get();
        } catch (const fc::RunInterrupted&) {
          if (!interrupted) throw;
        }
        if (interrupted) {
          PyErr_SetNone(PyExc_KeyboardInterrupt);
          throw py::error_already_set();
        }
        nlohmann::json side = fc::sidecar(*s, res);
        side["description"] = fc::loop_description(*s);
        return py::make_tuple(trace_columns(res.trace), side.dump(), res.wall_seconds);
      },
      py::arg("name_or_desc"), py::arg("is_desc"), py::arg("overrides"), py::arg("options_json"),
      py::arg("progress") = py::none(), py::arg("plant") = py::none());
  m.def(
      "_signal",
      [](const std::string& section, const py::object& t_obj) {
        // numbers only, any shape, read flat (numpy's cast reads None as nan, "2" as 2.0, True as 1.0)
        const auto t = fc::py_bind::numeric_array(t_obj, "t");
        if (!t) throw py::type_error("t: expected a number or an array of numbers");
        const fc::SignalSum sig = fc::make_signal(parse_json(section), "signal");
        py::array_t<double> v(t.size()), dv(t.size());
        const double* tp = t.data();
        double* vp = v.mutable_data();
        double* dvp = dv.mutable_data();
        for (py::ssize_t i = 0; i < t.size(); ++i) sig.eval(tp[i], vp[i], dvp[i]);
        return py::make_tuple(v, dv, sig.events());
      },
      py::arg("section"), py::arg("t"));

  m.def("_parse_grid", &fc::parse_grid, py::arg("key"), py::arg("text"));
  m.def("_metric_names", &fc::metric_names);
  m.def("_parse_spec", [](const std::string& text) { (void)fc::parse_condition(text); });
  m.def("_spec_holds", [](const std::string& text, const std::string& metrics) {
    return fc::parse_condition(text).holds(parse_json(metrics));
  });
  m.def(
      "_check_run_options",
      [](const std::string& desc, const std::string& options_json, const std::vector<std::string>& grid_keys,
         const std::vector<std::string>& draw_keys) {
        // A sweep's run options hold for every row: refused before any row runs, as the CLI does,
        // and so is a varied run option the rows would not use.
        const auto s = fc::make_loop(parse_json(desc));
        s->validate();
        const fc::RunOptions o = fc::options_from_json(parse_json(options_json), true);
        const fc::RunSettings r = fc::resolve_options(o, *s);
        (void)fc::atol_state_indices(r.atol_states, s->state_names());
        fc::SweepSpec spec;
        for (const auto& k : grid_keys) spec.grid.emplace_back(k, std::vector<double>{});
        for (const auto& k : draw_keys) spec.draws.push_back(fc::SweepDraw{k, "", 0.0, 0.0});
        fc::check_varied_options(*s, spec, o);
      },
      py::arg("description"), py::arg("options"), py::arg("grid_keys"), py::arg("draw_keys"));
  m.def(
      "_sweep_expand",
      [](const std::string& desc, const std::string& spec_json) {
        const nlohmann::json j = parse_json(spec_json);
        fc::SweepSpec spec;
        for (const auto& g : j.at("grid")) spec.grid.emplace_back(g.at(0).get<std::string>(), g.at(1).get<std::vector<double>>());
        for (const auto& d : j.at("draws")) spec.draws.push_back(fc::parse_draw(d.at(0).get<std::string>(), d.at(1).get<std::string>()));
        spec.n = j.at("n").get<long>();
        spec.seed = j.at("seed").get<std::uint64_t>();
        nlohmann::json rows = nlohmann::json::array();
        for (const auto& r : fc::expand_sweep(parse_json(desc), spec)) rows.push_back(fc::to_json(r));
        return rows.dump();
      },
      py::arg("description"), py::arg("spec"));
  m.def(
      "_sweep_run",
      [](const std::string& desc, const std::string& rows_json, const std::string& options_json, int jobs,
         py::object progress) {
        const nlohmann::json d = parse_json(desc);
        std::vector<fc::SweepRow> rows;
        for (const auto& r : parse_json(rows_json)) rows.push_back(fc::sweep_row_from_json(r));
        const fc::RunOptions opt = fc::options_from_json(parse_json(options_json), true);
        std::atomic<long> done{0};
        std::atomic<bool> stop{false};
        bool interrupted = false;
        std::vector<fc::SweepResult> results;
        // The runs go on worker threads without the GIL; this thread wakes every 0.1 s to report
        // progress and to see a Ctrl-C, which stops the workers after their current run.
        int threads = 0;
        auto fut = std::async(std::launch::async,
                              [&] { return fc::run_sweep(d, rows, opt, jobs, &done, &stop, &threads); });
        long reported = 0;
        while (true) {
          std::future_status st;
          {
            py::gil_scoped_release release;
            st = fut.wait_for(std::chrono::milliseconds(100));
          }
          try {
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
            const long now = done.load();
            if (!progress.is_none() && now != reported && !interrupted) {
              progress(now - reported);
              reported = now;
            }
          } catch (py::error_already_set& e) {
            stop = true;  // the workers finish their current run
            if (!e.matches(PyExc_KeyboardInterrupt)) {  // another error (a signal handler's, the callback's)
              py::gil_scoped_release release;           // wins once they have
              fut.wait();
              throw;
            }
            interrupted = true;  // Ctrl-C (also inside the callback): return what finished
          }
          if (st == std::future_status::ready) break;
        }
        {
          py::gil_scoped_release release;
          results = fut.get();
        }
        nlohmann::json out = nlohmann::json::array();
        for (const auto& r : results) out.push_back(fc::to_json(r));
        return py::make_tuple(out.dump(), interrupted, threads);
      },
      py::arg("description"), py::arg("rows"), py::arg("options"), py::arg("jobs"), py::arg("progress") = py::none());

  m.def(
      "_rhs_seconds",
      [](const std::string& name_or_desc, bool is_desc, const std::string& overrides, long n,
         const std::string& options_json) {
        auto s = load(name_or_desc, is_desc);
        apply_overrides(*s, overrides);
        const fc::RunOptions opt = fc::options_from_json(parse_json(options_json), true);
        py::gil_scoped_release release;
        return s->rhs_seconds(n, opt);
      },
      py::arg("name_or_desc"), py::arg("is_desc"), py::arg("overrides"), py::arg("n") = 1000000,
      py::arg("options_json") = "{}");
  m.def(
      "_write_trace",
      [](const std::string& path, const std::vector<std::string>& names, const std::vector<py::array_t<double>>& cols,
         const std::string& sidecar_text, bool with_sidecar) {
        fc::io::OutputTarget target;
        try {  // the same checks as the CLI's -o, reported as the file error they are here
          target = fc::io::output_target(path, true, with_sidecar);
        } catch (const std::invalid_argument& e) {
          std::string msg = e.what();
          if (msg.rfind("--out: ", 0) == 0) msg = msg.substr(7);
          throw std::runtime_error(msg);
        }
        if (target.kind != fc::io::OutputTarget::Kind::file)
          throw std::runtime_error(path + ": a trace file needs a regular file name (not '-' or /dev/null)");
        fc::io::write_output(target, trace_from(names, cols), sidecar_text);
      },
      py::arg("path"), py::arg("names"), py::arg("columns"), py::arg("sidecar_text"), py::arg("with_sidecar"));
  m.def("_read_trace_csv", [](const std::string& path) {
    const fc::io::Trace tr = fc::io::read_csv(path);
    return py::make_tuple(tr.names(), trace_columns(tr));
  });
  m.def("_write_text", &fc::io::write_text);

  m.def(
      "metrics",
      [](const py::object& t_obj, const py::object& e_obj, const py::object& u_obj, py::object saturated, double t0,
         double t1) {
        using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
        const auto numbers = [](const py::object& x, const char* name) {
          return fc::py_bind::numeric_array(x, name);  // None, text and bools are no samples
        };
        const DArray t = numbers(t_obj, "t"), e = numbers(e_obj, "e"), u = numbers(u_obj, "u");
        const py::ssize_t n = t.size();
        if (e.size() != n || u.size() != n) throw py::value_error("t, e and u must have the same length");
        py::array_t<bool> sat;
        if (!saturated.is_none()) {
          const py::array raw = py::array::ensure(saturated);
          if (!raw || raw.dtype().kind() != 'b')  // numpy would read "a" or 0.5 as true
            throw py::type_error("saturated: expected a boolean array like t, got " +
                                 (raw ? "an array of dtype " + std::string(py::str(raw.dtype()))
                                      : std::string(py::str(py::type::of(saturated).attr("__name__")))));
          sat = py::array_t<bool>::ensure(saturated);
          if (!sat || sat.size() != n) throw py::value_error("saturated must be a boolean array like t");
        }
        // What the sum would otherwise turn into a silent answer (a reversed window gives zeros, a
        // NaN in e hides from max |e|) is refused by name.
        const auto num = [](double v) { return fc::io::format_number(v); };
        if (!(t0 < t1))
          throw py::value_error("window = [" + num(t0) + ", " + num(t1) + "]: must be [t0, t1] with t0 < t1");
        const double *tp = t.data(), *ep = e.data(), *up = u.data();
        long inside = 0;
        const auto at = [&num](const char* name, py::ssize_t i, double v) {
          return std::string(name) + "[" + std::to_string(i) + "] = " + num(v);
        };
        for (py::ssize_t i = 0; i < n; ++i) {
          if (!std::isfinite(tp[i])) throw py::value_error(at("t", i, tp[i]) + ": must be finite");
          if (i > 0 && tp[i] < tp[i - 1])
            throw py::value_error(at("t", i, tp[i]) + ": t must not decrease (" + at("t", i - 1, tp[i - 1]) + ")");
          if (!std::isfinite(ep[i])) throw py::value_error(at("e", i, ep[i]) + ": must be finite");
          if (!std::isfinite(up[i])) throw py::value_error(at("u", i, up[i]) + ": must be finite");
          if (tp[i] >= t0 && tp[i] <= t1) ++inside;
        }
        if (inside == 0)
          throw py::value_error("window = [" + num(t0) + ", " + num(t1) + "]: holds no sample of t" +
                                (n > 0 ? " (t runs over [" + num(tp[0]) + ", " + num(tp[n - 1]) + "])" : std::string()));
        fc::MetricsAccumulator<double> acc(t0, t1);
        for (py::ssize_t i = 0; i < n; ++i) acc.add(tp[i], ep[i], up[i], saturated.is_none() ? false : sat.data()[i]);
        const auto r = acc.result();
        py::dict d;
        d["window"] = py::make_tuple(r.t_begin, r.t_end);
        d["iae"] = r.iae;
        d["ise"] = r.ise;
        d["itae"] = r.itae;
        d["rms_error"] = r.rms;
        d["max_abs_error"] = r.max_abs_error;
        d["chattering"] = r.chattering;
        d["control_energy"] = r.control_energy;
        d["saturated_fraction"] = r.saturated_fraction;
        return d;
      },
      py::arg("t"), py::arg("e"), py::arg("u"), py::arg("saturated") = py::none(),
      py::arg("t0") = -INFINITY, py::arg("t1") = INFINITY,
      R"(Closed-loop metrics of an error e(t) and input u(t) over the window [t0, t1].

Parameters
----------
t, e, u : array_like
    Sample times (non-decreasing), tracking error and control input, of equal length; every sample
    finite, inside the window or not.
saturated : array_like of bool, optional
    Where the input was at a limit (for the saturated fraction).
t0, t1 : float
    Window, t0 < t1, holding at least one sample; samples outside it are ignored.

Returns
-------
dict
    iae, ise, itae (trapezoidal integrals), rms_error, max_abs_error, chattering (total variation
    of u per unit time), control_energy (integral of u^2), saturated_fraction, and the window
    actually covered.

Raises
------
ValueError
    A window that is not t0 < t1 or holds no sample, a t that decreases, or a value that is not
    finite (named by its index).
)");
}
