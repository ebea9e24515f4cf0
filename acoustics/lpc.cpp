#include "acoustics/lpc.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "acoustics/resample.h"
#include "src/core/error.h"

namespace orosim::acoustics {

std::vector<double> burg(const std::vector<double>& x, int order, double* error) {
  const int n = static_cast<int>(x.size());
  if (order < 1 || n <= order) throw InputError("burg: need more samples than the order");
  // Forward and backward prediction errors, f[i] and b[i] for the current stage m, valid
  // for i = m .. n-1 (b delayed by one); the reflection coefficient k minimises the sum of
  // their energies (Burg 1967), and the Levinson recursion updates the predictor.
  std::vector<double> f(x), b(x), a(order, 0.0), prev;
  double energy = 0;
  for (double v : x) energy += v * v;
  energy /= n;
  for (int m = 1; m <= order; ++m) {
    double num = 0, den = 0;
    for (int i = m; i < n; ++i) {
      num += f[i] * b[i - 1];
      den += f[i] * f[i] + b[i - 1] * b[i - 1];
    }
    const double k = den > 0 ? -2 * num / den : 0.0;
    // Update from the end so that b[i-1] is still the previous stage's value.
    for (int i = n - 1; i >= m; --i) {
      const double fi = f[i], bi = b[i - 1];
      f[i] = fi + k * bi;
      b[i] = bi + k * fi;
    }
    prev.assign(a.begin(), a.begin() + (m - 1));
    for (int j = 1; j < m; ++j) a[j - 1] = prev[j - 1] + k * prev[m - j - 1];
    a[m - 1] = k;
    energy *= 1 - k * k;
  }
  if (error) *error = energy;
  return a;
}

std::vector<std::complex<double>> predictorRoots(const std::vector<double>& a) {
  const int p = static_cast<int>(a.size());
  if (p == 0) return {};
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(p, p);
  for (int j = 0; j < p; ++j) C(0, j) = -a[j];
  for (int i = 1; i < p; ++i) C(i, i - 1) = 1;
  Eigen::EigenSolver<Eigen::MatrixXd> es(C, false);
  std::vector<std::complex<double>> z(p);
  for (int i = 0; i < p; ++i) z[i] = es.eigenvalues()[i];
  return z;
}

std::vector<Formant> polesToFormants(const std::vector<double>& a, double fs, double fmin, double fmax) {
  std::vector<Formant> out;
  for (std::complex<double> z : predictorRoots(a)) {
    if (!(z.imag() > 0)) continue;
    const double r = std::abs(z);
    if (r > 1) z = 1.0 / std::conj(z);  // reflect into the unit circle (same |H| shape, stable)
    const double f = std::arg(z) * fs / (2 * M_PI), bw = -std::log(std::abs(z)) * fs / M_PI;
    if (f >= fmin && f <= fmax) out.push_back({f, bw});
  }
  std::sort(out.begin(), out.end(), [](const Formant& x, const Formant& y) { return x.frequency < y.frequency; });
  return out;
}

std::vector<FormantFrame> formantsBurg(const std::vector<double>& x, double fs, const BurgOptions& o) {
  if (!(fs > 0) || o.maxFormants < 1 || !(o.ceiling > 0) || !(o.windowLength > 0) || !(o.timeStep > 0) ||
      !(o.preEmphasisFrom >= 0))
    throw InputError("formantsBurg: bad options (rate, formants, ceiling, window, step, pre-emphasis)");
  const double fa = 2 * o.ceiling;  // analysis rate
  std::vector<double> s = resample(x, fs, fa);
  if (o.preEmphasisFrom > 0) {
    const double alpha = std::exp(-2 * M_PI * o.preEmphasisFrom / fa);
    for (std::size_t i = s.size(); i-- > 1;) s[i] -= alpha * s[i - 1];
  }
  const double dx = 1 / fa, duration = s.size() * dx, physical = 2 * o.windowLength;
  std::vector<FormantFrame> frames;
  if (duration < physical) return frames;
  const int nframes = static_cast<int>(std::floor((duration - physical) / o.timeStep)) + 1;
  const double t1 = 0.5 * (duration - (nframes - 1) * o.timeStep);  // centre of frame 0 from the signal's left edge
  const int nw = static_cast<int>(std::floor(physical / dx));
  std::vector<double> window(nw);
  const double edge = std::exp(-12.0), imid = 0.5 * (nw + 1);
  for (int i = 1; i <= nw; ++i)
    window[i - 1] = (std::exp(-48.0 * (i - imid) * (i - imid) / ((nw + 1.0) * (nw + 1.0))) - edge) / (1 - edge);
  const int order = 2 * o.maxFormants;
  std::vector<double> frame(nw);
  for (int k = 0; k < nframes; ++k) {
    // Sample i sits at time i dx (the input's axis); the signal spans [-dx/2, (n - 1/2) dx].
    const double t = t1 - 0.5 * dx + k * o.timeStep;
    const long first = static_cast<long>(std::lround(t / dx - 0.5 * (nw - 1)));
    bool any = false;
    for (int i = 0; i < nw; ++i) {
      const long j = first + i;
      frame[i] = (j >= 0 && j < static_cast<long>(s.size()) ? s[j] : 0.0) * window[i];
      any = any || frame[i] != 0;
    }
    FormantFrame fr{t, {}};
    if (any) {
      std::vector<Formant> f = polesToFormants(burg(frame, order), fa, o.safetyMargin, o.ceiling - o.safetyMargin);
      if (static_cast<int>(f.size()) > o.maxFormants) f.resize(o.maxFormants);
      fr.formants = std::move(f);
    }
    frames.push_back(std::move(fr));
  }
  return frames;
}

double formantCeiling(double L, double c, int n) {
  if (!(L > 0) || !(c > 0) || n < 1) throw InputError("formantCeiling: length, sound speed and count must be positive");
  return n * c / (2 * L);
}

double meanFormant(const std::vector<FormantFrame>& frames, int index, double t0, double t1) {
  double sum = 0;
  int count = 0;
  for (const FormantFrame& f : frames)
    if (f.time >= t0 && f.time <= t1 && index < static_cast<int>(f.formants.size())) {
      sum += f.formants[index].frequency;
      ++count;
    }
  return count ? sum / count : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace orosim::acoustics
