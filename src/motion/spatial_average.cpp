#include "src/motion/spatial_average.h"

#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "src/core/error.h"

namespace orosim::motion {

std::vector<Vec3> sphereStencil(const DisplacementField& u, double r) {
  if (!(r >= 0) || !std::isfinite(r))
    throw InputError(u.name() + ": averaging radius " + std::to_string(r) + " mm; expected a finite radius >= 0");
  std::vector<Vec3> out{Vec3::Zero()};
  const Mat3& A = u.indexToWorld();
  // |n| = |A^-1 A n| <= ||A^-1||_F |A n|, so |n_a| <= r ||A^-1||_F bounds the search.
  const int m = int(std::ceil(r * A.inverse().norm()));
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
Vec3 average(const DisplacementField& u, const std::vector<Vec3>& stencil, const Vec3& x, int* samples,
             const core::Image* roi) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (std::size_t s = 0; s < stencil.size(); ++s) {
    const Vec3 y = x + stencil[s];
    Vec3 v;
    if (roi) {
      if (!u.sampleInRoi(y, *roi, &v)) continue;
    } else if (s == 0) {
      v = u(y);  // the centre, by the outside policy
    } else if (u.contains(y)) {
      v = u(y);
    } else {
      continue;
    }
    sum += v;
    ++n;
  }
  if (samples) *samples = n;
  if (n == 0) {
    std::ostringstream m;
    m << u.name() << ": no voxel of the region of interest in the averaging sphere around (" << x.x() << " " << x.y() << " " << x.z() << ") mm; expected the point in the tissue";
    throw InputError(m.str());
  }
  return sum / n;
}
}  // namespace

Vec3 sphereAverage(const DisplacementField& u, const Vec3& x, double r, int* samples, const core::Image* roi) {
  return average(u, sphereStencil(u, r), x, samples, roi);
}

DisplacementField sphereAverageField(const DisplacementField& u, double r, const core::Image* roi) {
  const std::vector<Vec3> stencil = sphereStencil(u, r);
  DisplacementField out = DisplacementField::zeros(u.dims(), u.image().affine, u.name() + " (averaged in " +
                                                                                    std::to_string(r) + " mm spheres)");
  out.setOutsidePolicy(u.outsidePolicy());
  forEachVoxel(u.dims(), [&](int i, int j, int k) {
    out.setVoxel(i, j, k, u.inRoi(roi, i, j, k) ? average(u, stencil, u.worldOf(i, j, k), nullptr, roi) : u.voxel(i, j, k));
  });
  return out;
}

}  // namespace orosim::motion
