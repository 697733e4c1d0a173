// Numbers as text for messages (setup time only: these allocate). One place for the whole project.
#pragma once

#include <charconv>
#include <cmath>
#include <sstream>
#include <string>

namespace refshape::io {

// Round-trip exact in its shortest form (std::to_chars: the fewest digits that read back to the same
// double, so 5.99 and not 5.9900000000000002): for values a user must be able to type back.
// inf / -inf / nan as printf spells them.
inline std::string NumberText(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// 6 significant digits: for measured or derived values in messages ("speed 19.7551 rad/s").
inline std::string ShortNumberText(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace refshape::io
