// refshape._refshape: the C++ side of `import refshape` (python/README.md). The Python package
// (python/refshape/__init__.py) re-exports it and adds what is plain Python (run and sweep folders
// read as pandas DataFrames, metrics flattened).
//
// GIL: run(), sweep() and the set-up of a run release it; a Python strategy takes it back for each
// of its ticks (python_strategy.h). Errors: io::InputError -> refshape.InputError (a ValueError),
// io::Interrupted -> KeyboardInterrupt, any other std::exception -> refshape.RunError (a
// RuntimeError); each carries the CLI's one-line message.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <yaml-cpp/yaml.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "python_strategy.h"
#include "refshape/io/input_error.h"
#include "refshape/io/output_path.h"
#include "refshape/io/stop_signal.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/schema.h"
#include "refshape/run_folder/writer.h"
#include "refshape/shaper/reference_strategy.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/run_scenario.h"
#include "refshape/sim/simulation.h"
#include "refshape/sim/strategy_registry.h"
#include "refshape/experiments/sweep/sweep_engine.h"
#include "refshape/experiments/sweep/sweep_launch.h"
#include "version.h"

namespace refshape::python {
namespace {

namespace fs = std::filesystem;

PyObject* g_error = nullptr;        // refshape.Error
PyObject* g_input_error = nullptr;  // refshape.InputError(Error, ValueError)
PyObject* g_run_error = nullptr;    // refshape.RunError(Error, RuntimeError)

// ---- scenario values <-> Python ----------------------------------------------------------------

// A Python value as the YAML flow text `--set key=VALUE` takes: bool, int, float (shortest
// round-trip text), str (as written), a sequence (a flow list), a dict (a flow map).
std::string FlowText(py::handle v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v);
  if (py::isinstance<py::float_>(v) || py::hasattr(v, "__float__")) {
    if (py::isinstance<py::str>(v)) return v.cast<std::string>();
    const double d = v.cast<double>();
    if (std::isnan(d)) return ".nan";
    if (std::isinf(d)) return d > 0 ? ".inf" : "-.inf";
    return py::str(py::float_(d));  // repr: the shortest text that reads back exactly
  }
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::dict>(v)) {
    std::string out = "{";
    bool first = true;
    for (auto item : v.cast<py::dict>()) {
      out += (first ? "" : ", ") + std::string(py::str(item.first)) + ": " + FlowText(item.second);
      first = false;
    }
    return out + "}";
  }
  if (py::isinstance<py::iterable>(v)) {
    std::string out = "[";
    bool first = true;
    for (py::handle x : v.cast<py::iterable>()) {
      out += (first ? "" : ", ") + FlowText(x);
      first = false;
    }
    return out + "]";
  }
  throw py::type_error("refshape: a scenario value must be a bool, number, str, sequence or dict, not " +
                       std::string(py::str(py::type::handle_of(v).attr("__name__"))));
}

// A resolved scenario's YAML node as a Python value: whole numbers int, other numbers float,
// true/false bool, null None, else str; lists and maps.
py::object YamlToPy(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Sequence: {
      py::list l;
      for (const YAML::Node& x : n) l.append(YamlToPy(x));
      return std::move(l);
    }
    case YAML::NodeType::Map: {
      py::dict d;
      for (const auto& kv : n) d[py::str(kv.first.as<std::string>())] = YamlToPy(kv.second);
      return std::move(d);
    }
    case YAML::NodeType::Scalar: {
      const std::string s = n.Scalar();
      if (n.Tag() == "!") return py::str(s);  // quoted
      if (s == "true") return py::bool_(true);
      if (s == "false") return py::bool_(false);
      if (s == "null" || s == "~") return py::none();
      long long i = 0;
      if (YAML::convert<long long>::decode(n, i) && s.find_first_of(".eE") == std::string::npos)
        return py::int_(i);
      double d = 0;
      if (YAML::convert<double>::decode(n, d)) return py::float_(d);
      return py::str(s);
    }
    default:
      return py::none();
  }
}

// ---- Scenario -----------------------------------------------------------------------------------

// refshape.Scenario: a scenario file with overrides, loaded and checked as `refshape run --set`
// does; every change re-reads it, so a bad value is refused where it is set.
class PyScenario {
 public:
  PyScenario(fs::path file, std::vector<io::Override> overrides)
      : file_(std::move(file)), overrides_(std::move(overrides)) {
    Reload();
  }
  const sim::Scenario& scenario() const { return scenario_; }
  const fs::path& file() const { return file_; }
  const std::vector<io::Override>& overrides() const { return overrides_; }
  const std::string& text() const { return text_; }

  void Set(const std::string& key, const std::string& value) {
    std::vector<io::Override> next = overrides_;
    next.push_back({key, value});
    sim::Scenario s = sim::LoadScenario(file_, next);  // throws: nothing changed
    overrides_ = std::move(next);
    scenario_ = std::move(s);
    text_ = sim::ResolvedScenarioYaml(scenario_);
  }
  py::object Get(const std::string& key) const {
    YAML::Node node = YAML::Load(text_);
    std::string walked;
    std::size_t start = 0;
    while (true) {
      const std::size_t dot = key.find('.', start);
      const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      walked += (walked.empty() ? "" : ".") + part;
      if (!node.IsMap() || !node[part])
        throw io::InputError({file_.string(), 0}, "key '" + key + "'", key, "is not a key of the resolved scenario",
                             "a key path of scenarios/README.md (e.g. strategy.shaper.k); see Scenario.text");
      node = node[part];
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    return YamlToPy(node);
  }

 private:
  void Reload() {
    scenario_ = sim::LoadScenario(file_, overrides_);
    text_ = sim::ResolvedScenarioYaml(scenario_);
  }
  fs::path file_;
  std::vector<io::Override> overrides_;
  sim::Scenario scenario_;
  std::string text_;
};

std::vector<io::Override> OverridesFrom(py::object overrides) {
  std::vector<io::Override> out;
  if (overrides.is_none()) return out;
  if (py::isinstance<py::dict>(overrides)) {
    for (auto item : overrides.cast<py::dict>())
      out.push_back({item.first.cast<std::string>(), FlowText(item.second)});
    return out;
  }
  for (py::handle x : overrides.cast<py::iterable>()) out.push_back(io::ParseOverride(x.cast<std::string>()));
  return out;
}

// ---- Result ---------------------------------------------------------------------------------------

// One column of the record: where its values are (the first tick's) and how far apart.
struct ColumnView {
  std::string name;
  const char* data = nullptr;
  py::ssize_t stride = 0;
  bool flag = false;  // a 0/1 column (bool)
};

class PyResult {
 public:
  sim::SimulationResult r;
  std::string strategy;
  std::optional<fs::path> folder;
  std::string scenario_text;
  std::string metrics_json;
  std::vector<ColumnView> columns;

  // Every column of timeseries.csv (in its order), then the record's columns the CSV leaves out.
  void Index() {
    const auto& ticks = r.record.ticks;
    const std::size_t nj = r.record.joint_names.size();
    static const run_folder::TickSample k0{};
    const auto at = [](const void* member) {
      return static_cast<std::ptrdiff_t>(static_cast<const char*>(member) - reinterpret_cast<const char*>(&k0));
    };
    const char* base = ticks.empty() ? nullptr : reinterpret_cast<const char*>(ticks.data());
    const py::ssize_t row = sizeof(run_folder::TickSample);
    auto tick_col = [&](std::string name, const void* member, bool flag = false) {
      columns.push_back({std::move(name), base ? base + at(member) : nullptr, row, flag});
    };
    auto vec_col = [&](const std::string& name, const Eigen::Vector3d& v) {
      const char* ax[] = {"_x", "_y", "_z"};
      for (int a = 0; a < 3; ++a) tick_col(name + ax[a], &v[a]);
    };
    auto joint_col = [&](const std::string& name, const std::vector<double>& values) {
      for (std::size_t j = 0; j < nj; ++j)
        columns.push_back({name + "_" + r.record.joint_names[j],
                           values.empty() ? nullptr : reinterpret_cast<const char*>(values.data() + j),
                           static_cast<py::ssize_t>(nj * sizeof(double)), false});
    };
    for (const run_folder::ColumnGroup& g : run_folder::TimeseriesColumnGroups()) {
      const std::string n(g.name);
      if (n == "t") tick_col(n, &k0.t);
      else if (n == "sn") vec_col(n, k0.sn);
      else if (n == "sd") vec_col(n, k0.sd);
      else if (n == "s") vec_col(n, k0.s);
      else if (n == "f") vec_col(n, k0.f_meas);
      else if (n == "ft") vec_col(n, k0.f_true);
      else if (n == "fo") vec_col(n, k0.f_obstacle);
      else if (n == "latched") tick_col(n, &k0.detected, true);
      else if (n == "contact") tick_col(n, &k0.contact, true);
      else if (n == "penetration") tick_col(n, &k0.penetration);
      else if (n == "q") joint_col(n, r.record.q);
      else if (n == "qref") joint_col(n, r.record.q_ref);
      else if (n == "tau") joint_col(n, r.record.tau);
      else if (n == "obstacle") vec_col(n, k0.obstacle_position);
      else if (n == "obstacle_v") vec_col(n, k0.obstacle_velocity);
      else if (n == "obstacle_rot") vec_col(n, k0.obstacle_rotation);
      else if (n == "obstacle_w") vec_col(n, k0.obstacle_angular_velocity);
      else if (n == "z") vec_col(n, k0.shaper_z);
      else if (n == "if") vec_col(n, k0.shaper_if);
      else
        throw std::logic_error("refshape module: timeseries column group '" + n + "' has no view (python/src/module.cc)");
    }
    vec_col("x", k0.shaper_x);
    tick_col("tissue_depth", &k0.tissue_depth);
    tick_col("dome_compression", &k0.dome_compression);
  }
  const ColumnView& Find(const std::string& name) const {
    for (const ColumnView& c : columns)
      if (c.name == name) return c;
    throw py::key_error("'" + name + "' is not a column of the run; see Result.columns");
  }
};

// A zero-copy, read-only numpy view of one column; the Result owns the memory.
py::array ColumnArray(py::object self, const std::string& name) {
  const PyResult& res = self.cast<const PyResult&>();
  const ColumnView& c = res.Find(name);
  const py::ssize_t n = static_cast<py::ssize_t>(res.r.record.ticks.size());
  py::array a = c.flag ? py::array(py::dtype::of<bool>(), {n}, {c.stride}, c.data, self)
                       : py::array(py::dtype::of<double>(), {n}, {c.stride}, c.data, self);
  a.attr("flags").attr("writeable") = false;
  return a;
}

// q, q_ref or tau as a (ticks x joints) zero-copy view.
py::array JointArray(py::object self, const std::vector<double>& values) {
  const PyResult& res = self.cast<const PyResult&>();
  const py::ssize_t n = static_cast<py::ssize_t>(res.r.record.ticks.size());
  const py::ssize_t nj = static_cast<py::ssize_t>(res.r.record.joint_names.size());
  py::array a(py::dtype::of<double>(), {n, nj}, {static_cast<py::ssize_t>(nj * sizeof(double)),
                                               static_cast<py::ssize_t>(sizeof(double))},
              values.data(), self);
  a.attr("flags").attr("writeable") = false;
  return a;
}

// ---- run ------------------------------------------------------------------------------------------

bool OnMainThread() {
  py::object threading = py::module_::import("threading");
  return threading.attr("current_thread")().is(threading.attr("main_thread")());
}

std::string CommandLine(const std::string& what) {
  std::string line;
  py::object argv = py::module_::import("sys").attr("argv");
  for (py::handle a : argv) line += (line.empty() ? "" : " ") + std::string(py::str(a));
  return "python3 " + line + " (" + what + ")";
}

std::string StrategyName(py::handle obj) {
  py::handle type = py::type::handle_of(obj);
  return "python:" + std::string(py::str(type.attr("__module__"))) + "." +
         std::string(py::str(type.attr("__qualname__")));
}

std::shared_ptr<PyResult> Run(const PyScenario& sc, py::object strategy, std::optional<fs::path> out) {
  auto res = std::make_shared<PyResult>();
  const sim::Scenario& scenario = sc.scenario();
  const std::string line = CommandLine("refshape.run");
  const std::string name = strategy.is_none() ? std::string() : StrategyName(strategy);
  if (out) io::CheckOutput(*out, run_folder::RunFolderOutput({sc.file()}));
  std::unique_ptr<sim::Simulation> sim;
  {
    py::gil_scoped_release release;
    sim = std::make_unique<sim::Simulation>(scenario);
  }
  PythonStrategy* py_strategy = nullptr;
  if (!strategy.is_none()) {
    auto s = std::make_unique<PythonStrategy>(strategy, sim->facts().num_dofs);
    py_strategy = s.get();
    sim->OverrideStrategy(std::move(s), name);
  }
  // SIGINT/SIGTERM stop the run (KeyboardInterrupt) when it runs on the main thread; the guard
  // gives Python its handlers back after it.
  std::optional<io::StopSignalGuard> stop;
  if (OnMainThread()) stop.emplace(io::SecondSignal::kCount);
  {
    py::gil_scoped_release release;
    if (out) {
      run_folder::RunInfo info;
      info.tool_version = kVersion;
      info.git_revision = kGitRevision;
      info.command_line = line;
      res->r = sim::RunScenario(scenario, *sim, *out, info);
    } else {
      res->r = sim->Run();
    }
  }
  if (py_strategy)
    if (std::exception_ptr e = py_strategy->TakeError()) {
      sim.reset();
      std::rethrow_exception(e);
    }
  res->strategy = sim->strategy_name();
  {
    py::gil_scoped_release release;
    sim.reset();
  }
  res->folder = out;
  res->scenario_text = sc.text();
  run_folder::RunInfo info;
  info.strategy = res->strategy;
  info.status = res->r.status;
  info.seed = scenario.seed;
  res->metrics_json = run_folder::MetricsJson(res->r.metrics, info);
  res->Index();
  return res;
}

// ---- the law, step by step --------------------------------------------------------------------------

class PyLaw {
 public:
  explicit PyLaw(const PyScenario& sc) {
    const sim::StrategyConfig& c = sc.scenario().strategy;
    try {
      law_ = c.MakeLaw();
    } catch (const std::invalid_argument& e) {
      throw io::InputError({sc.file().string(), 0}, std::string("strategy: ") + e.what());
    }
    if (!law_) {
      std::string allowed;
      for (const auto& [id, name] : sim::StrategyRegistry::Global().names())
        if (sim::StrategyRegistry::Global().kind(id).make_law) allowed += (allowed.empty() ? "" : ", ") + std::string(name);
      throw io::InputError({sc.file().string(), 0}, "key 'strategy.type'", std::string(c.name()),
                           "is a torque-level strategy: it needs the robot (run the scenario instead)", allowed);
    }
  }
  py::array Step(double t, const Eigen::Vector3d& sn, const Eigen::Vector3d& f) {
    const Eigen::Vector3d& sd = law_->Step(t, sn, f);
    py::array_t<double> out(3);
    for (int i = 0; i < 3; ++i) out.mutable_data()[i] = sd[i];
    return std::move(out);
  }
  void Reset() { law_->Reset(); }
  bool detected() const { return law_->detected(); }
  double t_detect() const { return law_->t_detect(); }
  std::string name() const { return std::string(law_->name()); }
  py::object State() const {
    const shaper::ShaperState* s = law_->shaper_state();
    if (!s) return py::none();
    py::dict d;
    d["latched"] = s->latched;
    d["t_contact"] = s->t_contact;
    d["df"] = s->df;
    d["x"] = s->x;
    d["z"] = s->z;
    d["if_"] = s->if_value;
    d["sd"] = s->sd;
    return std::move(d);
  }

 private:
  std::unique_ptr<shaper::ReferenceStrategy> law_;
};

// ---- sweep ----------------------------------------------------------------------------------------

int Sweep(const std::string& file, const std::string& out, int jobs, bool yes, const std::string& runner,
          const std::string& executable) {
  experiments::SweepOptions o;
  o.sweep_file = file;
  o.out = out;
  o.jobs = jobs;
  o.yes = yes;
  o.runner = runner;
  o.executable = executable;
  o.progress_seconds = 1e9;  // no progress lines in an interpreter
  o.run_point = experiments::RunPointInThisProcess(kVersion, kGitRevision);  // never touches Python
  std::optional<io::StopSignalGuard> stop;
  if (OnMainThread()) stop.emplace(io::SecondSignal::kCount);
  int rc = 0;
  {
    py::gil_scoped_release release;
    rc = experiments::RunSweep(o);
  }
  if (rc == experiments::kSweepExitInterrupted) throw io::Interrupted{io::LastStopSignal() ? io::LastStopSignal() : SIGINT};
  return rc;
}

}  // namespace

void DefineModule(py::module_& m) {
  m.doc() = "refshape: reference shaping for safe robot reaction to unexpected contacts (python/README.md)";
  g_error = PyErr_NewException("refshape.Error", PyExc_Exception, nullptr);
  py::tuple input_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_input_error = PyErr_NewException("refshape.InputError", input_bases.ptr(), nullptr);
  py::tuple run_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_RuntimeError));
  g_run_error = PyErr_NewException("refshape.RunError", run_bases.ptr(), nullptr);
  m.attr("Error") = py::handle(g_error);
  m.attr("InputError") = py::handle(g_input_error);
  m.attr("RunError") = py::handle(g_run_error);
  py::register_exception_translator([](std::exception_ptr p) {
    if (!p) return;
    try {
      std::rethrow_exception(p);
    } catch (const io::InputError& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const io::Interrupted& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.signal == SIGTERM ? "SIGTERM" : "SIGINT");
    } catch (const py::builtin_exception&) {
      throw;  // pybind11's own (TypeError, KeyError, ...): its default translator
    } catch (const py::error_already_set&) {
      throw;  // a Python exception (a strategy's): restored as it was
    } catch (const std::exception& e) {
      PyErr_SetString(g_run_error, e.what());
    }
  });

  m.attr("__version__") = kVersion;
  m.attr("git_revision") = kGitRevision;
  m.def("data_dir", &sim::DataDir, "The data folder (robots/, scenarios/) this module found (sim/README.md)");

  py::class_<PyScenario>(m, "Scenario", "A scenario file with overrides, checked as `refshape run --set` checks it")
      .def(py::init([](const fs::path& file, py::object overrides) {
             return std::make_unique<PyScenario>(file, OverridesFrom(std::move(overrides)));
           }),
           py::arg("file"), py::arg("overrides") = py::none(),
           "overrides: {key.path: value} (values as Python values) or ['key.path=VALUE', ...]")
      .def("__getitem__", &PyScenario::Get, py::arg("key"), "A value of the resolved scenario by key path")
      .def("__setitem__",
           [](PyScenario& s, const std::string& key, py::handle value) { s.Set(key, FlowText(value)); },
           "Override a key (re-read and checked now: a bad value raises InputError and changes nothing)")
      .def("get", &PyScenario::Get, py::arg("key"))
      .def("set", [](PyScenario& s, const std::string& key, py::handle value) { s.Set(key, FlowText(value)); })
      .def("copy", [](const PyScenario& s) { return PyScenario(s.file(), s.overrides()); })
      .def_property_readonly("file", &PyScenario::file)
      .def_property_readonly("overrides",
                             [](const PyScenario& s) {
                               std::vector<std::string> out;
                               for (const io::Override& o : s.overrides()) out.push_back(o.path + "=" + o.value);
                               return out;
                             })
      .def_property_readonly("text", &PyScenario::text, "The fully resolved scenario (scenario.resolved.yaml)")
      .def("__repr__", [](const PyScenario& s) {
        return "refshape.Scenario('" + s.file().string() + "', " + std::to_string(s.overrides().size()) +
               " overrides)";
      });

  py::class_<PyTick>(m, "Tick", "What a Python strategy sees at one tick (arrays overwritten every tick)")
      .def_readonly("t", &PyTick::t, "time [s]")
      .def_readonly("sn", &PyTick::sn, "nominal reference [m], world frame")
      .def_readonly("f", &PyTick::f, "measured force on the robot [N], world frame")
      .def_readonly("s", &PyTick::s, "the controlled point now [m]")
      .def_readonly("q", &PyTick::q, "joint positions now [rad]");

  py::class_<PyCommand>(m, "Command", "What a strategy's step() may return instead of the bare reference sd")
      .def(py::init([](py::object sd, bool detected, std::string mode, py::object tau_extra, py::object q_ref,
                       py::object qd_ref, py::object z, py::object if_, py::object x) {
             PyCommand c;
             c.sd = std::move(sd);
             c.detected = detected;
             c.mode = std::move(mode);
             c.tau_extra = std::move(tau_extra);
             c.q_ref = std::move(q_ref);
             c.qd_ref = std::move(qd_ref);
             c.z = std::move(z);
             c.if_value = std::move(if_);
             c.x = std::move(x);
             return c;
           }),
           py::arg("sd"), py::arg("detected") = false, py::arg("mode") = "position",
           py::arg("tau_extra") = py::none(), py::arg("q_ref") = py::none(), py::arg("qd_ref") = py::none(),
           py::arg("z") = py::none(), py::arg("if_") = py::none(), py::arg("x") = py::none())
      .def_readwrite("sd", &PyCommand::sd)
      .def_readwrite("detected", &PyCommand::detected)
      .def_readwrite("mode", &PyCommand::mode)
      .def_readwrite("tau_extra", &PyCommand::tau_extra)
      .def_readwrite("q_ref", &PyCommand::q_ref)
      .def_readwrite("qd_ref", &PyCommand::qd_ref)
      .def_readwrite("z", &PyCommand::z)
      .def_readwrite("if_", &PyCommand::if_value)
      .def_readwrite("x", &PyCommand::x);

  py::class_<PyResult, std::shared_ptr<PyResult>>(m, "_Result")
      .def_property_readonly("status", [](const PyResult& r) { return r.r.status; })
      .def_property_readonly("ok", [](const PyResult& r) { return r.r.ok(); })
      .def_property_readonly("strategy", [](const PyResult& r) { return r.strategy; })
      .def_property_readonly("folder", [](const PyResult& r) { return r.folder; })
      .def_property_readonly("wall_time", [](const PyResult& r) { return r.r.wall_time; })
      .def_property_readonly("simulated_time", [](const PyResult& r) { return r.r.simulated_time; })
      .def_property_readonly("dt", [](const PyResult& r) { return r.r.record.dt; })
      .def_property_readonly("scenario_text", [](const PyResult& r) { return r.scenario_text; })
      .def_property_readonly("metrics_json", [](const PyResult& r) { return r.metrics_json; })
      .def_property_readonly("joint_names", [](const PyResult& r) { return r.r.record.joint_names; })
      .def_property_readonly("columns",
                             [](const PyResult& r) {
                               std::vector<std::string> out;
                               for (const ColumnView& c : r.columns) out.push_back(c.name);
                               return out;
                             })
      .def("column", &ColumnArray, py::arg("name"))
      .def_property_readonly("q", [](py::object self) { return JointArray(self, self.cast<const PyResult&>().r.record.q); })
      .def_property_readonly("q_ref", [](py::object self) {
        return JointArray(self, self.cast<const PyResult&>().r.record.q_ref);
      })
      .def_property_readonly("tau", [](py::object self) {
        return JointArray(self, self.cast<const PyResult&>().r.record.tau);
      });

  m.def(
      "_run",
      [](const PyScenario& sc, py::object strategy, std::optional<fs::path> out) {
        return Run(sc, std::move(strategy), std::move(out));
      },
      py::arg("scenario"), py::arg("strategy") = py::none(), py::arg("out") = py::none());

  py::class_<PyLaw>(m, "Law", "The scenario's reference-level strategy (the shaper, ...), stepped by hand")
      .def(py::init<const PyScenario&>(), py::arg("scenario"))
      .def("step", &PyLaw::Step, py::arg("t"), py::arg("sn"), py::arg("f"),
           "One control sample: t [s], sn [m], f [N] (world frame) -> sd [m]")
      .def("reset", &PyLaw::Reset)
      .def_property_readonly("detected", &PyLaw::detected)
      .def_property_readonly("t_detect", &PyLaw::t_detect)
      .def_property_readonly("name", &PyLaw::name)
      .def_property_readonly("state", &PyLaw::State, "The shaper's state (df, x, z, if_, sd), None for the others");

  m.def("_sweep", &Sweep, py::arg("file"), py::arg("out"), py::arg("jobs"), py::arg("yes"), py::arg("runner"),
        py::arg("executable"));
  m.def(
      "_check_run_folder", [](const fs::path& dir) { run_folder::CheckRunFolder(dir); }, py::arg("dir"));
  m.def("_sweep_folder_ownership", &experiments::SweepFolderOwnership, py::arg("dir"));
  m.def("metric_schema", [] {
    py::list out;
    for (const run_folder::MetricInfo& i : run_folder::MetricSchema()) {
      py::dict d;
      d["name"] = std::string(i.name);
      d["unit"] = std::string(i.unit);
      d["label"] = std::string(i.label);
      d["meaning"] = std::string(i.meaning);
      out.append(d);
    }
    return out;
  }, "Every metric of metrics.json: name (as summary.csv flattens it), unit, label, meaning");
  m.def("column_schema", [](const std::vector<std::string>& joints) {
    py::list out;
    for (const run_folder::Column& c : run_folder::TimeseriesColumns(joints)) {
      py::dict d;
      d["name"] = c.name;
      d["unit"] = c.unit;
      d["frame"] = c.frame;
      d["meaning"] = c.meaning;
      out.append(d);
    }
    return out;
  }, py::arg("joint_names"), "Every column of timeseries.csv for a run with these joints");
}

}  // namespace refshape::python

PYBIND11_MODULE(_refshape, m) { refshape::python::DefineModule(m); }
