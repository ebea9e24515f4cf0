// Helpers shared by the acoustics tests.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "acoustics/tube.h"

namespace orosim::acoustics::test_util {

// Frequencies of the local maxima of m (on the grid f) that dominate +-30 grid points and
// are within 30 dB (amplitude 0.03) of the strongest: the resonances of a spectrum.
inline std::vector<double> peaks(const std::vector<double>& f, const std::vector<double>& m) {
  std::vector<double> p;
  const int w = 30;
  const double top = *std::max_element(m.begin(), m.end());
  for (std::size_t i = w; i + w < m.size(); ++i) {
    bool dominant = m[i] >= 0.03 * top;
    for (std::size_t k = i - w; k <= i + w && dominant; ++k) dominant = m[k] <= m[i];
    if (dominant) p.push_back(f[i]);
  }
  return p;
}

inline AreaFunction uniformTube(double A, double L, int n) {
  AreaFunction a;
  a.area.assign(n, A);
  a.length.assign(n, L / n);
  return a;
}

// Fundamental frequency of x[from, to) by the normalised autocorrelation maximum over lags
// of 1/fmax .. 1/fmin, refined by parabolic interpolation; 0 when nothing periodic (peak
// correlation below 0.5).
inline double autocorrelationF0(const std::vector<double>& x, double fs, std::size_t from, std::size_t to,
                                double fmin = 50, double fmax = 500) {
  double mean = 0;
  for (std::size_t i = from; i < to; ++i) mean += x[i];
  mean /= double(to - from);
  const int lo = static_cast<int>(fs / fmax), hi = static_cast<int>(fs / fmin);
  std::vector<double> r(hi + 2, 0.0);
  for (int lag = lo - 1; lag <= hi + 1; ++lag) {
    double s = 0, e0 = 0, e1 = 0;
    for (std::size_t i = from; i + lag < to; ++i) {
      const double a = x[i] - mean, b = x[i + lag] - mean;
      s += a * b;
      e0 += a * a;
      e1 += b * b;
    }
    r[lag] = e0 > 0 && e1 > 0 ? s / std::sqrt(e0 * e1) : 0.0;
  }
  double top = 0;
  for (int lag = lo; lag <= hi; ++lag) top = std::max(top, r[lag]);
  if (top < 0.5) return 0.0;
  // The first local maximum within 10 % of the best: a slightly alternating waveform
  // correlates marginally better at twice its period, which is not its f0.
  int best = lo;
  for (int lag = lo; lag <= hi; ++lag)
    if (r[lag] >= 0.9 * top && r[lag] >= r[lag - 1] && r[lag] >= r[lag + 1]) {
      best = lag;
      break;
    }
  const double y0 = r[best - 1], y1 = r[best], y2 = r[best + 1], d = y0 - 2 * y1 + y2;
  const double off = d != 0 ? 0.5 * (y0 - y2) / d : 0.0;
  return fs / (best + off);
}

inline double rms(const std::vector<double>& x, std::size_t from, std::size_t to) {
  double mean = 0, s = 0;
  for (std::size_t i = from; i < to; ++i) mean += x[i];
  mean /= double(to - from);
  for (std::size_t i = from; i < to; ++i) s += (x[i] - mean) * (x[i] - mean);
  return std::sqrt(s / double(to - from));
}

}  // namespace orosim::acoustics::test_util
