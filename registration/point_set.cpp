#include "registration/point_set.h"

#include <cmath>
#include <limits>

#include "src/core/error.h"

namespace orosim::registration {

PointSet toPointSet(const std::vector<core::Vec3>& pts) {
  PointSet p(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) p.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  return p;
}

std::vector<core::Vec3> toVec3List(const PointSet& p) {
  if (p.cols() != 3) throw InputError("toVec3List: expected 3 columns, got " + std::to_string(p.cols()));
  std::vector<core::Vec3> out(static_cast<std::size_t>(p.rows()));
  for (Eigen::Index i = 0; i < p.rows(); ++i) out[static_cast<std::size_t>(i)] = p.row(i).transpose();
  return out;
}

void validatePointSet(const PointSet& p, const std::string& what, int minPoints) {
  if (p.cols() != 2 && p.cols() != 3)
    throw InputError(what + ": expected 2 or 3 coordinates per point, got " + std::to_string(p.cols()));
  if (p.rows() < minPoints)
    throw InputError(what + ": expected at least " + std::to_string(minPoints) + " points, got " +
                     std::to_string(p.rows()));
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    if (!p.row(i).allFinite())
      throw InputError(what + ": point " + std::to_string(i) + " has a non-finite coordinate");
}

Normalisation Normalisation::of(const PointSet& p) {
  Normalisation n;
  n.shift = p.colwise().mean();
  n.scale = std::sqrt((p.rowwise() - n.shift).squaredNorm() / static_cast<double>(p.rows()));
  if (!(n.scale > 0)) throw InputError("CPD normalisation: all points of the moving set coincide");
  return n;
}

PointSet Normalisation::apply(const PointSet& p) const { return (p.rowwise() - shift) / scale; }
PointSet Normalisation::undo(const PointSet& p) const { return (p * scale).rowwise() + shift; }

std::vector<int> farthestPointSample(const PointSet& p, int count) {
  const Eigen::Index n = p.rows();
  std::vector<int> out;
  if (count >= n) {
    for (Eigen::Index i = 0; i < n; ++i) out.push_back(static_cast<int>(i));
    return out;
  }
  if (count <= 0) return out;
  Eigen::Index first = 0;
  (p.rowwise() - p.colwise().mean()).rowwise().squaredNorm().minCoeff(&first);
  Eigen::VectorXd d = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  Eigen::Index next = first;
  for (int k = 0; k < count; ++k) {
    out.push_back(static_cast<int>(next));
    d = d.cwiseMin((p.rowwise() - p.row(next)).rowwise().squaredNorm());
    d.maxCoeff(&next);
  }
  return out;
}

std::vector<int> strideSample(int rows, int count) {
  std::vector<int> out;
  if (count <= 0) return out;
  const int k = std::max(1, (rows + count - 1) / count);
  for (int i = 0; i < rows; i += k) out.push_back(i);
  return out;
}

PointSet selectRows(const PointSet& p, const std::vector<int>& rows) {
  PointSet out(static_cast<Eigen::Index>(rows.size()), p.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = p.row(rows[i]);
  return out;
}

}  // namespace orosim::registration
