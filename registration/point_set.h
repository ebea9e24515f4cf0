// Point sets for registration: one point per row (D = 2 or 3 columns), any unit. Conversion
// from core's Vec3 lists, validation, the similarity normalisation CPD runs in, and the two
// deterministic subsamplings (farthest-point for clean surfaces, stride for noisy data).
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "src/core/mesh.h"

namespace orosim::registration {

using PointSet = Eigen::MatrixXd;  // rows = points, cols = dimension (2 or 3)

PointSet toPointSet(const std::vector<core::Vec3>& pts);
std::vector<core::Vec3> toVec3List(const PointSet& p);  // p must have 3 columns

// Throws InputError naming `what` unless p has at least `minPoints` rows, 2 or 3 columns and
// finite coordinates (the message names the first bad point).
void validatePointSet(const PointSet& p, const std::string& what, int minPoints = 1);

// x_normalised = (x - shift) / scale. CPD normalises both sets with the moving set's centroid
// and RMS radius, so every length parameter (beta, sigma) is relative to the moving set.
struct Normalisation {
  Eigen::RowVectorXd shift;
  double scale = 1;
  static Normalisation of(const PointSet& p);  // InputError if all points coincide
  PointSet apply(const PointSet& p) const;
  PointSet undo(const PointSet& p) const;
};

// `count` indices of p by farthest-point sampling from the point nearest the centroid
// (deterministic; all indices when count >= rows).
std::vector<int> farthestPointSample(const PointSet& p, int count);
// Every k-th row (k = ceil(rows / count)); keeps the mix of inliers and outliers of noisy data.
std::vector<int> strideSample(int rows, int count);
PointSet selectRows(const PointSet& p, const std::vector<int>& rows);

}  // namespace orosim::registration
