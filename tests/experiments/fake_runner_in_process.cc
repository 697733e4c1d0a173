// The fake `refshape run` as a function, FakeRunnerMain(argc, argv), for the tests of the sweep's
// fork runner (a forked child calls it where the real one calls the library's run of a point).
#define FAKE_RUNNER_IN_PROCESS
#include "fake_runner.cc"
