// PythonStrategy: a reaction strategy written in Python, run as the strategy stage of the one tick
// loop (sim/tick_strategy.h), in place of the scenario's own (Simulation::OverrideStrategy).
//
// Per tick it takes the GIL, fills the Tick's arrays in place (t, sn, f, s, q: numpy views of this
// object's buffers, created once), calls `obj.step(tick)` and reads what it returns: a sequence of
// three numbers (the reference sd; not detected), or a refshape.Command (sd, detected, the
// controller's mode, an added torque, a joint reference, the law state z / If / x for the record).
// An exception raised by step(), or a return value that is none of these, is kept: the tick gives a
// non-finite reference, which stops the run (the loop's divergence check), and the run re-raises
// it (TakeError). Everything Python-side is touched with the GIL held; the destructor takes it.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <exception>
#include <memory>
#include <string>

#include "refshape/sim/tick_strategy.h"

namespace refshape::python {

namespace py = pybind11;

// What a Python strategy sees at one tick (refshape.Tick). The arrays are numpy arrays (read-only to
// Python) that the strategy overwrites every tick: copy what you keep.
struct PyTick {
  double t = 0.0;
  py::array sn, f, s, q;
};

// What step() may return instead of a bare reference (refshape.Command).
struct PyCommand {
  py::object sd, tau_extra, q_ref, qd_ref, z, if_value, x;
  bool detected = false;
  std::string mode = "position";  // or "gravity_compensation"
};

class PythonStrategy final : public sim::TickStrategy {
 public:
  // `obj` has a callable `step`; n_dofs = the controller's joints. Call with the GIL held.
  PythonStrategy(py::object obj, int n_dofs);
  ~PythonStrategy() override;
  void Step(const sim::StrategyInput& in, sim::StrategyCommand* out) noexcept override;
  // The exception step() raised (or the bad return value's TypeError), or null.
  std::exception_ptr TakeError() { return std::exchange(error_, nullptr); }

 private:
  void Read(py::handle result, sim::StrategyCommand* out);
  struct State;
  std::unique_ptr<State> py_;  // every Python object (destroyed with the GIL held)
  int n_;
  double *sn_ = nullptr, *f_ = nullptr, *s_ = nullptr, *q_ = nullptr;  // the Tick's arrays' data
  Eigen::VectorXd tau_extra_, q_ref_, qd_ref_;
  shaper::ShaperState law_state_;
  std::exception_ptr error_;
};

}  // namespace refshape::python
