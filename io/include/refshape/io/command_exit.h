// The exit code of a command, one rule for refshape's main and for each run a sweep forks (the
// README's "Exit codes"): what the command returns; 2 for io::InputError (bad input or usage), with
// "refshape: error: <message>" on stderr; 130 / 143 for io::Interrupted (SIGINT / SIGTERM), with
// every registered temporary removed and "refshape: interrupted by ...; nothing half-written is
// left"; 1 for anything else thrown ("refshape: failed: <what>", e.g. a full disk).
#pragma once

#include <functional>

namespace refshape::io {

inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitBadInput = 2;

int ExitCodeOfCommand(const std::function<int()>& command);

}  // namespace refshape::io
