#include "fem/embedded_point.h"

#include "src/core/element_shape.h"
#include "src/core/error.h"

namespace orosim::fem {

EmbeddedPoint::EmbeddedPoint(const core::VolumeMesh& mesh, const core::MaterialPoint& p) : p_(p) {
  if (p.element < 0 || p.element >= static_cast<int>(mesh.cells.size()))
    throw InputError("embedded point: element " + std::to_string(p.element) + " is not in the mesh");
  const core::Cell& c = mesh.cells[p.element];
  Eigen::VectorXd N;
  Eigen::MatrixXd dN;
  core::shapeFunctions(c.type, p.xi, N, dN);
  for (int a = 0; a < c.size(); ++a) w_.emplace_back(c.v[a], N[a]);
}

EmbeddedPoint EmbeddedPoint::atReferencePosition(const core::VolumeMesh& mesh, const Vec3& X, double tol) {
  if (const std::optional<core::MaterialPoint> p = core::locatePoint(mesh, X, tol)) return EmbeddedPoint(mesh, *p);
  throw InputError("embedded point at (" + std::to_string(X[0]) + ", " + std::to_string(X[1]) + ", " + std::to_string(X[2]) +
                   ") m is outside the mesh");
}

Vec3 EmbeddedPoint::position(const Vector& x) const {
  Vec3 p = Vec3::Zero();
  for (const auto& [n, w] : w_) p += w * x.segment<3>(3 * n);
  return p;
}

}  // namespace orosim::fem
