// The names and values of the experiment files (sweep files, the reproduction protocol): one rule
// each, shared by their readers so that a sweep and the protocol refuse the same things alike.
#pragma once

#include <cctype>
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

#include "refshape/io/input_error.h"

namespace refshape::experiments {

// A plain name: 1 to `max_size` letters, digits, '_' and the `extra` characters (a stage, unknown,
// claim or case name: it becomes a folder name, a summary.csv cell, a band case's name).
inline bool IsPlainName(std::string_view s, std::string_view extra = "", std::size_t max_size = std::string_view::npos) {
  if (s.empty() || s.size() > max_size) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || extra.find(c) != std::string_view::npos))
      return false;
  return true;
}

// A scenario key path as `refshape run --set` takes it: dot-separated parts of letters, digits and
// '_', none empty.
inline bool IsKeyPath(std::string_view key) {
  return IsPlainName(key, ".") && key.front() != '.' && key.back() != '.' && key.find("..") == std::string_view::npos;
}

// Throws, naming `what` (e.g. "key 'set'") at `where`, unless `key` is a key path.
inline void CheckKeyPath(const std::string& key, const io::InputLocation& where, const std::string& what) {
  if (!IsKeyPath(key))
    throw io::InputError(where, what, key, "is not a key path",
                         "a scenario key path such as strategy.shaper.k (letters, digits, '_', '.')");
}

// A whole number in digits ("100000", never "1e+05", which the scenario's whole-number reader
// refuses); for |v| below 2^53, where every whole double prints exactly.
inline std::string WholeNumberText(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

}  // namespace refshape::experiments
