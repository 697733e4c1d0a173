// The sweep engine as a program of its own, for the tests that must signal or SIGKILL a whole
// sweep:
//   sweep_driver SWEEP.yaml OUT_DIR JOBS RUNNER [GRACE_S]
// With SWEEP_DRIVER_SHARD=I/N in the environment it runs that shard instead (--shard I/N).
// Exit codes as RunSweep (2 for bad input, with the one-line message on stderr).
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "refshape/io/input_error.h"
#include "refshape/experiments/sweep/sweep_engine.h"

int main(int argc, char** argv) {
  if (argc != 5 && argc != 6) {
    std::fprintf(stderr, "usage: sweep_driver SWEEP.yaml OUT_DIR JOBS RUNNER [GRACE_S]\n");
    return 2;
  }
  refshape::experiments::SweepOptions o;
  o.sweep_file = argv[1];
  o.out = argv[2];
  o.jobs = std::atoi(argv[3]);
  o.executable = argv[4];
  if (argc == 6) o.grace_period = std::atof(argv[5]);
  if (const char* shard = std::getenv("SWEEP_DRIVER_SHARD")) {
    o.action = refshape::experiments::SweepAction::kShard;
    o.shard = shard;
  }
  try {
    return refshape::experiments::RunSweep(o);
  } catch (const refshape::io::InputError& e) {
    std::fprintf(stderr, "refshape: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "refshape: failed: %s\n", e.what());
    return 1;
  }
}
