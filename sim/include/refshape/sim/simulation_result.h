// SimulationResult: what one run of the tick loop (tick_loop.h) returns: the record, the poses and
// the metrics computed from them (refshape::run_record), the status and the run's timings.
#pragma once

#include <string>

#include "refshape/run_folder/metrics.h"
#include "refshape/run_folder/record.h"

namespace refshape::sim {

struct SimulationResult {
  run_folder::RunRecord record;
  run_folder::PoseRecord poses;
  run_folder::RunMetrics metrics{};
  std::string status = "ok";  // "ok" or "diverged: <reason>"
  double wall_time = 0.0;     // of Run() [s]
  // Of the tick loop alone [s]: from the first tick to the last, without the record's set-up (its
  // memory is sized and touched before the first tick) and the metrics after the last.
  double loop_time = 0.0;
  double physics_time = 0.0;  // of that, inside Plant::Step [s] (the bare physics of the same world)
  double simulated_time = 0.0;
  bool ok() const { return status == "ok"; }
};

}  // namespace refshape::sim
