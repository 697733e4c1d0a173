#include "refshape/sim/io/input_error.h"

namespace refshape::sim {
namespace {

std::string Compose(const InputLocation& where, const std::string& key, const std::string& value,
                    const std::string& problem, const std::string& allowed) {
  std::string msg = LocationPrefix(where);
  if (!key.empty()) msg += key + ": ";
  msg += "value '" + value + "' " + problem;
  if (!allowed.empty()) msg += "; allowed: " + allowed;
  return msg;
}

// Keep the message on one line whatever the inputs held.
std::string OneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

std::string LocationPrefix(const InputLocation& where) {
  if (where.file.empty()) return {};
  if (where.line > 0) return where.file + ":" + std::to_string(where.line) + ": ";
  return where.file + ": ";
}

InputError::InputError(const InputLocation& where, const std::string& key,
                       const std::string& value, const std::string& problem,
                       const std::string& allowed)
    : std::runtime_error(OneLine(Compose(where, key, value, problem, allowed))), where_(where) {}

InputError::InputError(const InputLocation& where, const std::string& message)
    : std::runtime_error(OneLine(LocationPrefix(where) + message)), where_(where) {}

}  // namespace refshape::sim
