#pragma once
// Two printf conversions, fast: the characters printf("%.10g", v) and printf("%.6f", v) write in the
// C locale, byte for byte, for every double (tests/io/decimal_print_test.cc compares them with
// snprintf on millions of values of every magnitude, on exact ties and next to them).
//
// Why not std::to_chars: it is exact for any precision (libstdc++ uses Ryu printf: 128-bit table
// products per digit block) and costs ~450-550 instructions per number; timeseries.csv has ~50 numbers
// per row and a 6 s run 6,000 rows, so formatting was ~15 % of a whole `refshape run`. Ten significant
// digits need far less: the decimal mantissa round(|v| 10^k) with k = 9 - floor(log10 |v|) fits in an
// integer below 10^10, and |v| 10^k is computed as an unevaluated sum of two doubles (exact for
// 0 <= k <= 22, where 10^k is a double; within ~1e-30 relative otherwise). The rounding decision is
// trusted only when the fraction is more than 1e-9 from one half, far above that error; anything
// else (an exact tie such as 0.5 at the last digit, a value next to one, |v| outside
// [1e-34, 1e31], zero's sign aside) is handed to std::to_chars, which rounds exact ties to even as
// glibc's printf does. The cost is ~100 instructions per number.
//
// Both write into [first, last) and return one past the last character written, as std::to_chars'
// ptr; the caller provides room: 24 characters for PrintGeneral10, 330 for PrintFixed6 (DBL_MAX).

namespace refshape::io {

char* PrintGeneral10(char* first, char* last, double v);  // printf("%.10g", v)
char* PrintFixed6(char* first, char* last, double v);     // printf("%.6f", v)

}  // namespace refshape::io
