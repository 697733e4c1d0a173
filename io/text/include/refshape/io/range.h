// Range: the allowed values of one config number, written once beside the field it bounds (in the
// field's Serialize, see config_archive.h) and checked from there by every reader: the strict YAML
// reader (file, line, key, value and this range in the message) and the validate archive (a config
// built in code, checked by the component's constructor). Header-only, std only, so that the
// real-time shaper library can declare its own ranges.
//
// Also the names of an enum config value (ChoiceNames): the one list that the YAML reader accepts,
// the resolved text writes and the validate archive checks.
#pragma once

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "refshape/io/number_text.h"

namespace refshape::io {

// A closed or open interval for a number, with its unit for messages. A `whole` range admits whole
// numbers only (an int field). `unit` must be a string literal (it is not copied).
struct Range {
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;
  std::string_view unit;  // e.g. "N*s/m"; may be empty
  bool whole = false;

  static constexpr Range Positive(std::string_view unit = {}) { return {0.0, kInf, true, false, unit}; }
  static constexpr Range NonNegative(std::string_view unit = {}) {
    return {0.0, kInf, false, false, unit};
  }
  static constexpr Range Closed(double lo, double hi, std::string_view unit = {}) {
    return {lo, hi, false, false, unit};
  }
  // (lo, hi]
  static constexpr Range OpenClosed(double lo, double hi, std::string_view unit = {}) {
    return {lo, hi, true, false, unit};
  }
  static constexpr Range Any(std::string_view unit = {}) { return {-kInf, kInf, false, false, unit}; }
  // A whole number in [lo, hi].
  static constexpr Range Whole(long lo, long hi) {
    return {static_cast<double>(lo), static_cast<double>(hi), false, false, {}, true};
  }

  // Allocation-free: finite, inside the bounds, and whole if `whole`.
  bool Contains(double v) const noexcept {
    if (!std::isfinite(v)) return false;
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    if (whole && v != std::floor(v)) return false;
    return true;
  }

  // "a finite number > 0 (N*s/m)", "a finite number in [1, 2] (m)", "a whole number in [1, 100]".
  std::string Describe() const {
    if (whole) return "a whole number in [" + WholeText(lo) + ", " + WholeText(hi) + "]";
    std::string s = "a finite number";
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi && !lo_open && !hi_open) {
      s += " in [" + Text(lo) + ", " + Text(hi) + "]";
    } else {
      if (has_lo) s += std::string(lo_open ? " > " : " >= ") + Text(lo);
      if (has_lo && has_hi) s += " and";
      if (has_hi) s += std::string(hi_open ? " < " : " <= ") + Text(hi);
    }
    if (!unit.empty()) s += " (" + std::string(unit) + ")";
    return s;
  }

 private:
  static std::string Text(double v) { return NumberText(v); }  // shortest round-trip
  static std::string WholeText(double v) { return std::to_string(static_cast<long>(v)); }
};

// The names of an enum's values, in the order messages list them.
template <class E>
using ChoiceNames = std::span<const std::pair<E, std::string_view>>;

template <class E>
constexpr std::string_view ChoiceName(ChoiceNames<E> names, E value) noexcept {
  for (const auto& [v, name] : names)
    if (v == value) return name;
  return "unknown";
}

template <class E>
constexpr std::optional<E> ParseChoice(ChoiceNames<E> names, std::string_view text) noexcept {
  for (const auto& [v, name] : names)
    if (name == text) return v;
  return std::nullopt;
}

// "one of a, b, c"
template <class E>
std::string ChoiceList(ChoiceNames<E> names) {
  std::string list;
  for (const auto& [v, name] : names) list += (list.empty() ? "" : ", ") + std::string(name);
  return "one of " + list;
}

}  // namespace refshape::io
