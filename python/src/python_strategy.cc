#include "python_strategy.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace refshape::python {
namespace {

// A new float64 array of n values, read-only to Python; *data is where C++ writes them.
py::array TickArray(py::ssize_t n, double** data) {
  py::array_t<double> a(n);
  *data = a.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i) (*data)[i] = 0.0;
  a.attr("flags").attr("writeable") = false;
  return std::move(a);
}

// `v` as exactly n finite-or-not doubles; throws py::type_error naming `what` otherwise.
void ReadVector(py::handle v, Eigen::Index n, const char* what, double* out) {
  if (py::isinstance<py::array>(v)) {
    py::array_t<double, py::array::c_style | py::array::forcecast> a =
        py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
    if (!a || a.ndim() != 1 || a.shape(0) != n)
      throw py::type_error(std::string("refshape strategy: ") + what + " must hold " + std::to_string(n) +
                           " numbers");
    const double* d = a.data();
    for (Eigen::Index i = 0; i < n; ++i) out[i] = d[i];
    return;
  }
  if (!py::isinstance<py::sequence>(v) || py::isinstance<py::str>(v))
    throw py::type_error(std::string("refshape strategy: ") + what + " must be a sequence of " + std::to_string(n) +
                         " numbers, not " + std::string(py::str(py::type::handle_of(v).attr("__name__"))));
  py::sequence s = py::reinterpret_borrow<py::sequence>(v);
  if (static_cast<Eigen::Index>(s.size()) != n)
    throw py::type_error(std::string("refshape strategy: ") + what + " must hold " + std::to_string(n) +
                         " numbers, not " + std::to_string(s.size()));
  for (Eigen::Index i = 0; i < n; ++i) out[i] = s[static_cast<std::size_t>(i)].cast<double>();
}

}  // namespace

struct PythonStrategy::State {
  py::object obj, step;
  py::object tick;  // the refshape.Tick passed to every step()
  PyTick* tick_data = nullptr;
};

PythonStrategy::PythonStrategy(py::object obj, int n_dofs) : py_(std::make_unique<State>()), n_(n_dofs) {
  if (!py::hasattr(obj, "step") || !PyCallable_Check(obj.attr("step").ptr()))
    throw py::type_error("refshape.run: strategy= must be an object with a method step(tick) (python/README.md)");
  py_->obj = obj;
  py_->step = obj.attr("step");
  PyTick tick;
  tick.sn = TickArray(3, &sn_);
  tick.f = TickArray(3, &f_);
  tick.s = TickArray(3, &s_);
  tick.q = TickArray(n_dofs, &q_);
  py_->tick = py::cast(std::move(tick));
  py_->tick_data = py_->tick.cast<PyTick*>();
  tau_extra_ = Eigen::VectorXd::Zero(n_dofs);
  q_ref_ = Eigen::VectorXd::Zero(n_dofs);
  qd_ref_ = Eigen::VectorXd::Zero(n_dofs);
}

PythonStrategy::~PythonStrategy() {
  py::gil_scoped_acquire gil;
  py_.reset();
  error_ = nullptr;
}

void PythonStrategy::Read(py::handle r, sim::StrategyCommand* out) {
  if (py::isinstance<PyCommand>(r)) {
    const PyCommand& c = r.cast<const PyCommand&>();
    ReadVector(c.sd, 3, "Command.sd", out->sd.data());
    out->detected = c.detected;
    if (c.mode == "gravity_compensation")
      out->mode = sim::ControlMode::kGravityCompensation;
    else if (c.mode != "position")
      throw py::value_error("refshape strategy: Command.mode '" + c.mode +
                            "' is not a mode; allowed: position, gravity_compensation");
    if (!c.tau_extra.is_none()) {
      ReadVector(c.tau_extra, n_, "Command.tau_extra", tau_extra_.data());
      out->tau_extra = &tau_extra_;
    }
    if (c.q_ref.is_none() != c.qd_ref.is_none())
      throw py::value_error("refshape strategy: Command.q_ref and Command.qd_ref go together (a joint reference)");
    if (!c.q_ref.is_none()) {
      ReadVector(c.q_ref, n_, "Command.q_ref", q_ref_.data());
      ReadVector(c.qd_ref, n_, "Command.qd_ref", qd_ref_.data());
      out->q_ref = &q_ref_;
      out->qd_ref = &qd_ref_;
    }
    if (c.z.is_none() != c.if_value.is_none())
      throw py::value_error("refshape strategy: Command.z and Command.if_ go together (the law state)");
    if (!c.z.is_none()) {
      law_state_.latched = c.detected;
      ReadVector(c.z, 3, "Command.z", law_state_.z.data());
      ReadVector(c.if_value, 3, "Command.if_", law_state_.if_value.data());
      if (c.x.is_none())
        law_state_.x.setConstant(std::numeric_limits<double>::quiet_NaN());
      else
        ReadVector(c.x, 3, "Command.x", law_state_.x.data());
      out->shaper_state = &law_state_;
    }
    return;
  }
  ReadVector(r, 3, "step()'s return value (the reference sd, or a refshape.Command)", out->sd.data());
}

void PythonStrategy::Step(const sim::StrategyInput& in, sim::StrategyCommand* out) noexcept {
  *out = sim::StrategyCommand{};
  py::gil_scoped_acquire gil;
  if (error_) {  // a failed strategy: the run is stopping (non-finite reference)
    out->sd.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  try {
    py_->tick_data->t = in.t;
    for (int i = 0; i < 3; ++i) {
      sn_[i] = in.sn[i];
      f_[i] = in.f_meas[i];
      s_[i] = in.s[i];
    }
    if (in.q->size() != n_) throw std::logic_error("PythonStrategy: the joint state has an unexpected size");
    for (int i = 0; i < n_; ++i) q_[i] = (*in.q)[i];
    py::object r = py_->step(py_->tick);
    Read(r, out);
  } catch (...) {
    error_ = std::current_exception();
    *out = sim::StrategyCommand{};
    out->sd.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
}

}  // namespace refshape::python
