#include "src/motion/spatial_average.h"

#include <Eigen/SVD>
#include <cmath>

#include "src/core/error.h"

namespace orosim::motion {

std::vector<Vec3> sphereStencil(const DisplacementField& u, double r) {
  if (!(r >= 0) || !std::isfinite(r))
    throw InputError(u.name() + ": averaging radius " + std::to_string(r) + " mm; expected a finite radius >= 0");
  std::vector<Vec3> out{Vec3::Zero()};
  const Mat3& A = u.indexToWorld();
  // |A n| >= sigma_min |n|, so |n_a| <= r / sigma_min bounds the search.
  const double sigmaMin = Eigen::JacobiSVD<Mat3>(A).singularValues()[2];
  const int m = int(std::ceil(r / sigmaMin));
  const double r2 = r * r * (1 + 1e-12);
  for (int c = -m; c <= m; ++c)
    for (int b = -m; b <= m; ++b)
      for (int a = -m; a <= m; ++a) {
        if (a == 0 && b == 0 && c == 0) continue;
        const Vec3 o = A * Vec3(a, b, c);
        if (o.squaredNorm() <= r2) out.push_back(o);
      }
  return out;
}

namespace {
Vec3 average(const DisplacementField& u, const std::vector<Vec3>& stencil, const Vec3& x, int* samples) {
  Vec3 sum = u(x);
  int n = 1;
  for (std::size_t s = 1; s < stencil.size(); ++s) {
    const Vec3 y = x + stencil[s];
    if (!u.contains(y)) continue;
    sum += u(y);
    ++n;
  }
  if (samples) *samples = n;
  return sum / n;
}
}  // namespace

Vec3 sphereAverage(const DisplacementField& u, const Vec3& x, double r, int* samples) {
  return average(u, sphereStencil(u, r), x, samples);
}

DisplacementField sphereAverageField(const DisplacementField& u, double r) {
  const std::vector<Vec3> stencil = sphereStencil(u, r);
  DisplacementField out = DisplacementField::zeros(u.dims(), u.image().affine, u.name() + " (averaged in " +
                                                                                    std::to_string(r) + " mm spheres)");
  out.setOutsidePolicy(u.outsidePolicy());
  forEachVoxel(u.dims(), [&](int i, int j, int k) { out.setVoxel(i, j, k, average(u, stencil, u.worldOf(i, j, k), nullptr)); });
  return out;
}

}  // namespace orosim::motion
