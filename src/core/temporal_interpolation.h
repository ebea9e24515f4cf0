// Temporal regularisation: positions at the key time frames (TFs) interpolated to any time
// between the first and the last key.
//  - Linear: piecewise linear between key TFs (first seed, Sec. 2.3).
//  - NaturalCubic: the C2 cubic spline with zero second derivative at both ends.
//  - NotAKnotCubic: the C2 cubic spline whose third derivative is also continuous at the
//    second and the second-to-last keys (MATLAB's spline()); it reproduces any cubic
//    polynomial exactly. The default cubic of the second seed's "cubic interpolation".
// With two keys both cubics are the straight line; with three the not-a-knot spline is the
// parabola through them. Cubics may overshoot between keys (no monotonicity is enforced).
#pragma once
#include <string>
#include <vector>

#include "src/core/mesh.h"

namespace orosim::core {

enum class TemporalInterpolation { Linear, NaturalCubic, NotAKnotCubic };

const char* temporalInterpolationName(TemporalInterpolation kind);
// "linear", "natural-cubic", "cubic" / "not-a-knot-cubic"; InputError naming `where` otherwise.
TemporalInterpolation parseTemporalInterpolation(const std::string& name, const std::string& where);

// A scalar interpolant through (times[i], values[i]). InputError when there are fewer than
// two keys, the times are not strictly increasing or a value is not finite.
class KeyFrameInterpolant {
 public:
  KeyFrameInterpolant(std::vector<double> times, std::vector<double> values, TemporalInterpolation kind);
  // InputError for t outside [times.front(), times.back()] (no extrapolation).
  double operator()(double t) const;
  double derivative(double t) const;
  double secondDerivative(double t) const;

 private:
  int segment(double t) const;
  std::vector<double> t_, y_, m_;  // m_: second derivatives at the keys (zero for Linear)
};

// A 3D trajectory through key positions, interpolated at each query time.
std::vector<Vec3> interpolateTrajectory(const std::vector<double>& keyTimes, const std::vector<Vec3>& keyPositions,
                                        const std::vector<double>& queryTimes, TemporalInterpolation kind);

}  // namespace orosim::core
