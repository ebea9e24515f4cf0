#include "acoustics/resample.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "src/core/error.h"

namespace orosim::acoustics {

double besselI0(double x) {
  // Power series sum (x/2)^(2k) / (k!)^2; converges quickly for the beta <= 12 used here.
  double sum = 1, term = 1;
  const double q = 0.25 * x * x;
  for (int k = 1; k < 200; ++k) {
    term *= q / (double(k) * k);
    sum += term;
    if (term < 1e-17 * sum) break;
  }
  return sum;
}

std::vector<double> kaiserLowpass(int taps, double cutoff, double beta) {
  if (taps < 1 || taps % 2 == 0 || !(cutoff > 0 && cutoff < 0.5))
    throw InputError("kaiserLowpass: expected an odd number of taps and 0 < cutoff < 0.5");
  std::vector<double> h(taps);
  const int mid = taps / 2;
  const double i0b = besselI0(beta);
  double sum = 0;
  for (int k = 0; k < taps; ++k) {
    const double n = k - mid, r = mid > 0 ? n / mid : 0.0;
    const double sinc = n == 0 ? 2 * cutoff : std::sin(2 * M_PI * cutoff * n) / (M_PI * n);
    h[k] = sinc * besselI0(beta * std::sqrt(std::max(0.0, 1 - r * r))) / i0b;
    sum += h[k];
  }
  for (double& v : h) v /= sum;
  return h;
}

std::vector<double> decimationFilter(int factor) {
  if (factor < 1) throw InputError("decimationFilter: factor must be >= 1");
  if (factor == 1) return {1.0};
  // Kaiser: attenuation A dB needs beta = 0.1102 (A - 8.7) and N = (A - 7.95) / (14.36 df)
  // taps for a transition width df (cycles per sample).
  const double A = 70, pass = 0.42 / factor, stop = 0.5 / factor, df = stop - pass;
  int taps = static_cast<int>(std::ceil((A - 7.95) / (14.36 * df))) | 1;
  return kaiserLowpass(taps, 0.5 * (pass + stop), 0.1102 * (A - 8.7));
}

std::vector<double> decimate(const std::vector<double>& x, int factor, const std::vector<double>& h) {
  const long n = static_cast<long>(x.size()), taps = static_cast<long>(h.size()), mid = taps / 2;
  const long m = (n + factor - 1) / factor;
  std::vector<double> y(m, 0.0);
  for (long i = 0; i < m; ++i) {
    const long c = i * factor + mid;  // x index multiplying h[0]
    const long k0 = std::max(0L, c - (n - 1)), k1 = std::min(taps - 1, c);
    // Four partial sums: the loop vectorises without reassociating one accumulator.
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    long k = k0;
    for (; k + 3 <= k1; k += 4) {
      s0 += h[k] * x[c - k];
      s1 += h[k + 1] * x[c - k - 1];
      s2 += h[k + 2] * x[c - k - 2];
      s3 += h[k + 3] * x[c - k - 3];
    }
    for (; k <= k1; ++k) s0 += h[k] * x[c - k];
    y[i] = (s0 + s1) + (s2 + s3);
  }
  return y;
}

std::vector<double> resample(const std::vector<double>& x, double fsIn, double fsOut, int halfWidth) {
  if (!(fsIn > 0) || !(fsOut > 0) || halfWidth < 1) throw InputError("resample: rates and width must be positive");
  if (fsIn == fsOut) return x;
  const double fc = 0.5 * std::min(fsIn, fsOut);  // Hz
  const double halfSpan = halfWidth / (2 * fc);   // s: halfWidth zero crossings of the sinc
  // Kaiser window (beta 8) tabulated on |r| in [0, 1], linearly interpolated.
  const double beta = 8.0, i0b = besselI0(beta);
  constexpr int tableSize = 4096;
  std::vector<double> win(tableSize + 2);
  for (int j = 0; j <= tableSize + 1; ++j) {
    const double r = std::min(1.0, double(j) / tableSize);
    win[j] = besselI0(beta * std::sqrt(1 - r * r)) / i0b;
  }
  const long n = static_cast<long>(x.size());
  const long m = static_cast<long>(std::floor((n - 1) * fsOut / fsIn)) + 1;
  std::vector<double> y(std::max(0L, m));
  for (long i = 0; i < m; ++i) {
    const double t = i / fsOut;  // s
    const long lo = std::max(0L, static_cast<long>(std::ceil((t - halfSpan) * fsIn)));
    const long hi = std::min(n - 1, static_cast<long>(std::floor((t + halfSpan) * fsIn)));
    double s = 0;
    for (long k = lo; k <= hi; ++k) {
      const double tau = t - k / fsIn, u = std::min(1.0, std::abs(tau) / halfSpan) * tableSize, arg = 2 * fc * tau;
      const int j = static_cast<int>(u);
      const double w = win[j] + (u - j) * (win[j + 1] - win[j]);
      const double sinc = arg == 0 ? 1.0 : std::sin(M_PI * arg) / (M_PI * arg);
      s += x[k] * sinc * w;
    }
    y[i] = s * (2 * fc / fsIn);
  }
  return y;
}

}  // namespace orosim::acoustics
