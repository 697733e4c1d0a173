#include "refshape/io/decimal_print.h"

#include <charconv>
#include <cstdint>
#include <cstring>

namespace refshape::io {
namespace {

// x = hi + lo, |lo| <= ulp(hi) / 2: a double-length number.
struct Double2 {
  double hi;
  double lo;
};

// a * b exactly, as hi + lo (Dekker's product; no fused multiply-add assumed, the build targets
// baseline x86-64). Valid while |a|, |b| < 2^996: the callers keep |a| <= 1e31 and b <= 1e22.
Double2 TwoProduct(double a, double b) {
  constexpr double kSplit = 134217729.0;  // 2^27 + 1
  const double p = a * b;
  double t = kSplit * a;
  const double ah = t - (t - a), al = a - ah;
  t = kSplit * b;
  const double bh = t - (t - b), bl = b - bh;
  return {p, ((ah * bh - p) + ah * bl + al * bh) + al * bl};
}

constexpr double kPow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                               1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// a * 10^k for a > 0, -22 <= k <= 44 (1e-34 <= a <= 1e31 below), as a double-length number: exact for 0 <= k <= 22; otherwise
// within a few units of 2^-100 relative (one product or quotient with its exact error term).
Double2 ScaleByPow10(double a, int k) {
  if (k >= 0 && k <= 22) return TwoProduct(a, kPow10[k]);
  if (k > 22) {
    const Double2 y = TwoProduct(a, 1e22);
    const double p = kPow10[k - 22];
    const Double2 z = TwoProduct(y.hi, p);
    return {z.hi, z.lo + y.lo * p};
  }
  // k < 0: a / d with its remainder: q d = p + e exactly, a - p exact (p is within an ulp of a).
  const double d = kPow10[-k];
  const double q = a / d;
  const Double2 qd = TwoProduct(q, d);
  return {q, ((a - qd.hi) - qd.lo) / d};
}

// round(x) for a double-length x >= 0 below 2^53, or -1 when the fraction is within 1e-9 of one
// half, where the error of x could decide the rounding (the callers then ask std::to_chars).
std::int64_t RoundOrGiveUp(Double2 x) {
  std::int64_t f = static_cast<std::int64_t>(x.hi);  // truncation: floor for x.hi >= 0
  double frac = (x.hi - static_cast<double>(f)) + x.lo;  // x.hi - f is exact
  if (frac < 0.0) {
    --f;
    frac += 1.0;
  } else if (frac >= 1.0) {
    ++f;
    frac -= 1.0;
  }
  if (frac > 0.5 - 1e-9 && frac < 0.5 + 1e-9) return -1;
  return f + (frac > 0.5 ? 1 : 0);
}

// The n digits of m (m < 10^n, n <= 5), most significant first, in 32-bit arithmetic.
void Digits(std::uint32_t m, int n, char* out) {
  for (int i = n - 1; i >= 0; --i) {
    out[i] = static_cast<char>('0' + m % 10);
    m /= 10;
  }
}

// The 10 digits of m < 10^10 as two 5-digit halves (a 64-bit division by a constant once, then
// 32-bit arithmetic: half the instructions of ten 64-bit steps).
void TenDigits(std::uint64_t m, char* out) {
  const std::uint32_t high = static_cast<std::uint32_t>(m / 100000);
  Digits(high, 5, out);
  Digits(static_cast<std::uint32_t>(m - std::uint64_t{high} * 100000), 5, out + 5);
}

// Copies n <= 16 characters: one fixed 16-byte copy (two moves, no call) where the room allows.
char* Put(char* first, char* last, const char* from, int n) {
  if (last - first >= 16) {
    std::memcpy(first, from, 16);
  } else {
    std::memcpy(first, from, static_cast<std::size_t>(n));
  }
  return first + n;
}

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace

char* PrintGeneral10(char* first, char* last, double v) {
  const std::uint64_t bits = Bits(v);
  const bool negative = (bits >> 63) != 0;
  const double a = negative ? -v : v;
  if (a == 0.0) {  // "0" or "-0"
    if (negative) *first++ = '-';
    *first++ = '0';
    return first;
  }
  if (!(a >= 1e-34 && a <= 1e31))  // NaN, infinities, the extremes: the exact general path
    return std::to_chars(first, last, v, std::chars_format::general, 10).ptr;
  // floor(log10 a) is e2 log10(2) floored, or one more (a in [2^e2, 2^(e2+1))).
  const int e2 = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  int e10 = (e2 * 78913) >> 18;  // floor(e2 log10 2) for |e2| < 1650
  Double2 x = ScaleByPow10(a, 9 - e10);
  if (x.hi >= 1e10) x = ScaleByPow10(a, 9 - ++e10);
  std::int64_t m = RoundOrGiveUp(x);
  if (m < 1000000000 || m > 10000000000)  // a tie (or, defensively, a mis-scaled value)
    return std::to_chars(first, last, v, std::chars_format::general, 10).ptr;
  if (m == 10000000000) {  // rounded up into the next decade
    m = 1000000000;
    ++e10;
  }
  char d[32] = {};  // 10 digits, and room for Put's fixed-size copy from any of them
  TenDigits(static_cast<std::uint64_t>(m), d);
  int n = 10;  // significant digits kept: "%g" drops trailing zeros (no '#' flag)
  while (n > 1 && d[n - 1] == '0') --n;
  if (negative) *first++ = '-';
  if (e10 < -4 || e10 >= 10) {  // d.ddde+XX; here |e10| <= 35: always two exponent digits
    *first++ = d[0];
    if (n > 1) {
      *first++ = '.';
      first = Put(first, last, d + 1, n - 1);
    }
    *first++ = 'e';
    *first++ = e10 < 0 ? '-' : '+';
    const int ae = e10 < 0 ? -e10 : e10;
    *first++ = static_cast<char>('0' + ae / 10);
    *first++ = static_cast<char>('0' + ae % 10);
  } else if (e10 >= 0) {  // ddd.ddd: e10 + 1 integer digits
    first = Put(first, last, d, e10 + 1);
    if (n > e10 + 1) {
      *first++ = '.';
      first = Put(first, last, d + e10 + 1, n - e10 - 1);
    }
  } else {  // 0.000ddd: -e10 - 1 zeros after the point
    *first++ = '0';
    *first++ = '.';
    for (int i = 0; i < -e10 - 1; ++i) *first++ = '0';
    first = Put(first, last, d, n);
  }
  return first;
}

char* PrintFixed6(char* first, char* last, double v) {
  const std::uint64_t bits = Bits(v);
  const bool negative = (bits >> 63) != 0;
  const double a = negative ? -v : v;
  // Below 2^53 / 10^6 the scaled value's integer part is exact in a double; NaN fails the test.
  if (!(a < 9.0e9)) return std::to_chars(first, last, v, std::chars_format::fixed, 6).ptr;
  const std::int64_t m = RoundOrGiveUp(TwoProduct(a, 1e6));
  if (m < 0) return std::to_chars(first, last, v, std::chars_format::fixed, 6).ptr;
  if (negative) *first++ = '-';  // printf keeps the sign of a negative value that rounds to 0
  const std::uint64_t whole = static_cast<std::uint64_t>(m) / 1000000;
  const std::uint32_t micro = static_cast<std::uint32_t>(static_cast<std::uint64_t>(m) - whole * 1000000);
  char d[20];
  int n = 0;
  for (std::uint64_t w = whole;; w /= 10) {  // the integer part's digits, least significant first
    d[n++] = static_cast<char>('0' + w % 10);
    if (w < 10) break;
  }
  while (n > 0) *first++ = d[--n];
  *first++ = '.';
  Digits(micro / 10, 5, first);
  first[5] = static_cast<char>('0' + micro % 10);
  return first + 6;
}

}  // namespace refshape::io
