// Private to shaper/src: a number printed round-trip exact for validation messages.
#pragma once

#include <sstream>
#include <string>

namespace refshape::shaper::internal {

inline std::string NumberText(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace refshape::shaper::internal
