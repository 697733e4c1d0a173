#include "refshape/io/command_exit.h"

#include <csignal>
#include <exception>
#include <iostream>

#include "refshape/io/input_error.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/temporary.h"

namespace refshape::io {

int ExitCodeOfCommand(const std::function<int()>& command) {
  try {
    return command();
  } catch (const Interrupted& e) {
    RemoveRegisteredTemporaries();  // any a destructor on the way did not remove
    std::cerr << "refshape: interrupted by " << (e.signal == SIGTERM ? "SIGTERM" : "SIGINT")
              << "; nothing half-written is left\n";
    return e.ExitCode();
  } catch (const InputError& e) {
    std::cerr << "refshape: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    // Also a full disk: "<path>: write failed: ... (disk full?)", with nothing left half-written.
    std::cerr << "refshape: failed: " << e.what() << "\n";
    return kExitRunFailed;
  } catch (...) {
    std::cerr << "refshape: failed: unknown error\n";
    return kExitRunFailed;
  }
}

}  // namespace refshape::io
