// exp(x) for x in [-708, 0] to within 4e-16 relative, written so that GCC vectorises loops of
// it with plain SSE2 (about twice as fast as Eigen's SSE2 exp): x = k ln2 + r with k rounded
// by the 1.5 * 2^52 shifter, a degree-13 Taylor polynomial for |r| <= ln2 / 2, and 2^k built
// in the exponent bits. The CPD E-step and the Gaussian kernel spend most of their time here.
#pragma once
#include <cstdint>
#include <cstring>

namespace orosim::registration {

inline double fastExp(double x) {
  const double log2e = 1.4426950408889634, ln2hi = 0.693147180369123816490, ln2lo = 1.90821492927058770002e-10;
  const double shifter = 6755399441055744.0;  // 1.5 * 2^52: t's low mantissa bits hold round(x log2 e)
  const double t = x * log2e + shifter;
  const double k = t - shifter;
  std::int64_t bits;
  std::memcpy(&bits, &t, sizeof bits);
  const double r = (x - k * ln2hi) - k * ln2lo;
  double p = 1.0 / 6227020800.0;
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  const std::int64_t e = (bits + 1023) * (std::int64_t{1} << 52);  // 2^k (k >= -1022)
  double s;
  std::memcpy(&s, &e, sizeof s);
  return p * s;
}

// v[i] = exp(v[i]) in place; every v[i] must be in [-708, 0] (callers bound the exponent
// below at -700: exp = 1e-304, and no subnormal arithmetic).
inline void fastExpInPlace(double* v, long n) {
  for (long i = 0; i < n; ++i) v[i] = fastExp(v[i]);
}

}  // namespace orosim::registration
