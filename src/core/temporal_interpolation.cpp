#include "src/core/temporal_interpolation.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "src/core/error.h"

namespace orosim::core {

const char* temporalInterpolationName(TemporalInterpolation kind) {
  switch (kind) {
    case TemporalInterpolation::Linear: return "linear";
    case TemporalInterpolation::NaturalCubic: return "natural-cubic";
    case TemporalInterpolation::NotAKnotCubic: return "not-a-knot-cubic";
  }
  return "?";
}

TemporalInterpolation parseTemporalInterpolation(const std::string& name, const std::string& where) {
  if (name == "linear") return TemporalInterpolation::Linear;
  if (name == "natural-cubic") return TemporalInterpolation::NaturalCubic;
  if (name == "cubic" || name == "not-a-knot-cubic") return TemporalInterpolation::NotAKnotCubic;
  throw InputError(where + ": temporal interpolation '" + name +
                   "'; expected linear, natural-cubic, cubic or not-a-knot-cubic");
}

KeyFrameInterpolant::KeyFrameInterpolant(std::vector<double> times, std::vector<double> values,
                                         TemporalInterpolation kind)
    : t_(std::move(times)), y_(std::move(values)) {
  const int n = int(t_.size());
  if (n < 2 || y_.size() != t_.size())
    throw InputError("temporal interpolation: " + std::to_string(n) + " key times and " + std::to_string(y_.size()) +
                     " values; expected at least two keys with one value each");
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(t_[i]) || !std::isfinite(y_[i]))
      throw InputError("temporal interpolation: key " + std::to_string(i) + " is not finite");
    if (i > 0 && !(t_[i] > t_[i - 1]))
      throw InputError("temporal interpolation: key times must increase strictly (key " + std::to_string(i) + " at " +
                       std::to_string(t_[i]) + " s after " + std::to_string(t_[i - 1]) + " s)");
  }
  m_.assign(n, 0.0);
  if (kind == TemporalInterpolation::Linear || n == 2) return;
  // Second derivatives M: h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (d_i - d_{i-1}),
  // d_i the slope of segment i, plus one end condition on each side. n is the number of
  // key TFs (a handful), so a dense solve is fine.
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  auto h = [&](int i) { return t_[i + 1] - t_[i]; };
  for (int i = 1; i < n - 1; ++i) {
    K(i, i - 1) = h(i - 1);
    K(i, i) = 2 * (h(i - 1) + h(i));
    K(i, i + 1) = h(i);
    rhs[i] = 6 * ((y_[i + 1] - y_[i]) / h(i) - (y_[i] - y_[i - 1]) / h(i - 1));
  }
  if (kind == TemporalInterpolation::NaturalCubic) {
    K(0, 0) = 1;
    K(n - 1, n - 1) = 1;
  } else if (n == 3) {  // one parabola: M constant
    K(0, 0) = 1, K(0, 1) = -1;
    K(2, 2) = 1, K(2, 1) = -1;
  } else {  // third derivative continuous at keys 1 and n-2
    K(0, 0) = -h(1), K(0, 1) = h(0) + h(1), K(0, 2) = -h(0);
    K(n - 1, n - 3) = -h(n - 2), K(n - 1, n - 2) = h(n - 3) + h(n - 2), K(n - 1, n - 1) = -h(n - 3);
  }
  const Eigen::VectorXd M = K.partialPivLu().solve(rhs);
  for (int i = 0; i < n; ++i) m_[i] = M[i];
}

int KeyFrameInterpolant::segment(double t) const {
  if (!(t >= t_.front() - 1e-12 * (1 + std::abs(t_.front())) && t <= t_.back() + 1e-12 * (1 + std::abs(t_.back()))))
    throw InputError("temporal interpolation: time " + std::to_string(t) + " s is outside the key frames' span [" +
                     std::to_string(t_.front()) + ", " + std::to_string(t_.back()) + "] s (no extrapolation)");
  const int i = int(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
  return std::clamp(i, 0, int(t_.size()) - 2);
}

// On segment i with a = (t_{i+1} - t) / h, b = (t - t_i) / h:
// y = a y_i + b y_{i+1} + ((a^3 - a) M_i + (b^3 - b) M_{i+1}) h^2 / 6.
double KeyFrameInterpolant::operator()(double t) const {
  const int i = segment(t);
  const double h = t_[i + 1] - t_[i], a = (t_[i + 1] - t) / h, b = 1 - a;
  return a * y_[i] + b * y_[i + 1] + ((a * a * a - a) * m_[i] + (b * b * b - b) * m_[i + 1]) * h * h / 6;
}

double KeyFrameInterpolant::derivative(double t) const {
  const int i = segment(t);
  const double h = t_[i + 1] - t_[i], a = (t_[i + 1] - t) / h, b = 1 - a;
  return (y_[i + 1] - y_[i]) / h - (3 * a * a - 1) * h / 6 * m_[i] + (3 * b * b - 1) * h / 6 * m_[i + 1];
}

double KeyFrameInterpolant::secondDerivative(double t) const {
  const int i = segment(t);
  const double h = t_[i + 1] - t_[i], a = (t_[i + 1] - t) / h;
  return a * m_[i] + (1 - a) * m_[i + 1];
}

std::vector<Vec3> interpolateTrajectory(const std::vector<double>& keyTimes, const std::vector<Vec3>& keyPositions,
                                        const std::vector<double>& queryTimes, TemporalInterpolation kind) {
  std::vector<Vec3> out(queryTimes.size());
  for (int c = 0; c < 3; ++c) {
    std::vector<double> y;
    for (const Vec3& p : keyPositions) y.push_back(p[c]);
    const KeyFrameInterpolant f(keyTimes, y, kind);
    for (std::size_t q = 0; q < queryTimes.size(); ++q) out[q][c] = f(queryTimes[q]);
  }
  return out;
}

}  // namespace orosim::core
