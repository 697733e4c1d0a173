// io::PrintGeneral10 / PrintFixed6 against the C library's snprintf, which is the definition they
// promise to match byte for byte (decimal_print.h). Checked by mutation: with the tie test
// removed (decimal_print.cc, RoundOrGiveUp) the first two tests fail on exact ties.
#include "refshape/io/decimal_print.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>

namespace refshape::io {
namespace {

std::string Printf(const char* format, double v) {
  char buf[400];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string General10(double v) {
  char buf[400];
  char* const end = PrintGeneral10(buf, buf + sizeof buf, v);
  return std::string(buf, end);
}

std::string Fixed6(double v) {
  char buf[400];
  char* const end = PrintFixed6(buf, buf + sizeof buf, v);
  return std::string(buf, end);
}

double FromBits(std::uint64_t b) {
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

// Counts mismatches and reports the first few (a full report of millions would drown the log).
struct Checker {
  int failures = 0;
  void General(double v) {
    const std::string want = Printf("%.10g", v), got = General10(v);
    if (want != got && ++failures <= 10)
      ADD_FAILURE() << "%.10g of " << Printf("%.17g", v) << ": printf " << want << ", ours " << got;
  }
  void Fixed(double v) {
    const std::string want = Printf("%.6f", v), got = Fixed6(v);
    if (want != got && ++failures <= 10)
      ADD_FAILURE() << "%.6f of " << Printf("%.17g", v) << ": printf " << want << ", ours " << got;
  }
};

TEST(DecimalPrint, SpecialValuesAndTheEdgesOfTheFastRange) {
  Checker c;
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {0.0, -0.0, 1.0, -1.0, 0.1, 0.5, 1e-5, 1e-4, 9.9999999995e-5, 0.0001, 123456789012.0,
                   1e9, 1e10, 9999999999.0, 9999999999.5, 9999999999.4999, 99999.999995, 1e-34, 1e31,
                   std::nextafter(1e-34, 0.0), std::nextafter(1e31, inf), 1e-35, 1e32, 1e300,
                   std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::min(),
                   std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(), inf,
                   -inf, std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN(),
                   9.0e9, std::nextafter(9.0e9, 0.0), 4503599627.3705, 0.0000005, 0.0000015, 0.0000025,
                   -0.0000005, -1e-9, 2.5, 1.25, 0.125}) {
    c.General(v);
    c.General(-v);
    c.Fixed(v);
    c.Fixed(-v);
  }
  // Every power of ten the formats meet, and its neighbours.
  for (int e = -40; e <= 40; ++e) {
    const double p = std::pow(10.0, e);
    for (double v : {p, std::nextafter(p, 0.0), std::nextafter(p, inf), 9.9999999995 * p, 9.99999999949 * p}) {
      c.General(v);
      c.Fixed(v);
    }
  }
  EXPECT_EQ(c.failures, 0);
}

// Exact ties at the last printed digit (the fraction is exactly one half): printf rounds them to
// even, and the fast path must hand them on. Their neighbours one ulp away round the other way.
TEST(DecimalPrint, ExactTiesAndTheirNeighbours) {
  Checker c;
  std::mt19937_64 rng(2026);
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 20000; ++i) {
    // (m + 1/2) 10^p with a 10-digit m: an exact tie at the tenth significant digit (representable
    // for 0 <= p <= 5: (2m + 1) 5 10^(p-1) is an integer below 2^53).
    const double m = static_cast<double>(1000000000ull + rng() % 9000000000ull);
    const int p = static_cast<int>(rng() % 6);
    const double tie10 = p == 0 ? (2 * m + 1) * 0.5 : (2 * m + 1) * 5.0 * std::pow(10.0, p - 1);
    // odd / 128: times 10^6 it ends in exactly .5 (5^6 2^6 / 2^7), a tie at the sixth decimal.
    const double tie6 = static_cast<double>(2 * (rng() % 500000000000ull) + 1) / 128.0;
    for (double v : {tie10, tie6}) {
      for (double w : {v, std::nextafter(v, 0.0), std::nextafter(v, inf)}) {
        c.General(w);
        c.General(-w);
        c.Fixed(w);
        c.Fixed(-w);
      }
    }
  }
  EXPECT_EQ(c.failures, 0);
}

// Random doubles (150,000 of each kind; 1.2 million conversions): every bit pattern's magnitude (uniform bits), the magnitudes a run writes
// (uniform over decades 1e-40..1e40), decimals with few digits (0.123, typical of configured
// values), and time stamps (%.6f of k * 1 ms).
TEST(DecimalPrint, RandomValuesOfEveryKindPrintAsPrintfPrints) {
  Checker c;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> decade(-40.0, 40.0);
  for (int i = 0; i < 150000; ++i) {
    const double any = FromBits(rng());
    const double run = (rng() & 1 ? -1.0 : 1.0) * std::pow(10.0, decade(rng));
    const double decimal = static_cast<double>(static_cast<std::int64_t>(rng() % 2000001) - 1000000) /
                           std::pow(10.0, static_cast<double>(rng() % 12));
    const double stamp = 0.001 * static_cast<double>(rng() % 100000000);
    for (double v : {any, run, decimal, stamp}) c.General(v);
    for (double v : {run, decimal, stamp, stamp * 1e-3}) c.Fixed(v);
    if (c.failures > 10) break;
  }
  EXPECT_EQ(c.failures, 0);
}

}  // namespace
}  // namespace refshape::io
