#include "src/motion/field_inversion.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "src/core/error.h"

namespace orosim::motion {

namespace {

// Newton on F(v) = v + u(x + v) from v, backtracking on |F|.
void newton(const DisplacementField& u, const Vec3& x, double tol, int maxIter, PointInversion& p) {
  Mat3 G;
  Vec3 F = p.v + u.sample(x + p.v, &G);
  double r = F.norm();
  for (int it = 1; it <= maxIter && r >= tol; ++it) {
    const Mat3 J = Mat3::Identity() + G;
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-12)) return;
    const Vec3 step = -J.inverse() * F;
    double s = 1;
    bool improved = false;
    for (int h = 0; h < 20; ++h, s *= 0.5) {
      const Vec3 vt = p.v + s * step;
      Mat3 Gt;
      const Vec3 Ft = vt + u.sample(x + vt, &Gt);
      if (Ft.norm() < r) {
        p.v = vt;
        F = Ft;
        G = Gt;
        r = Ft.norm();
        improved = true;
        break;
      }
    }
    p.newtonIterations = it;
    if (!improved) break;
  }
  p.residual = r;
  p.converged = r < tol;
}

}  // namespace

PointInversion invertAtPoint(const DisplacementField& u, const Vec3& x, const InversionOptions& o) {
  const double tol = o.toleranceVoxels * u.minSpacing();
  PointInversion p;
  Vec3 v = Vec3::Zero();
  Vec3 uv = u(x);
  double r = (v + uv).norm();  // residual of v
  Vec3 best = v;
  double bestR = r;
  int k = 0;
  while (r >= tol && k < o.maxFixedPointIterations) {
    v = -uv;
    ++k;
    uv = u(x + v);
    const double rn = (v + uv).norm();
    if (rn < bestR) {
      best = v;
      bestR = rn;
    }
    if (rn > r) break;  // diverging: not a contraction here
    r = rn;
  }
  p.fixedPointIterations = k;
  p.v = best;
  p.residual = bestR;
  if (bestR < tol) {
    p.converged = true;
    return p;
  }
  p.newton = true;
  newton(u, x, tol, o.maxNewtonIterations, p);
  return p;
}

DisplacementField invertField(const DisplacementField& u, const InversionOptions& o, InversionReport* report) {
  InversionReport rep;
  rep.minJacobian = u.requireNoFolding(o.roi);
  DisplacementField v = DisplacementField::zeros(u.dims(), u.image().affine, "inverse of " + u.name());
  v.setOutsidePolicy(u.outsidePolicy());
  double sumIter = 0;
  forEachVoxel(u.dims(), [&](int i, int j, int k) {
    const PointInversion p = invertAtPoint(u, u.worldOf(i, j, k), o);
    ++rep.voxels;
    v.setVoxel(i, j, k, p.v);
    if (!p.converged) {
      if (!u.inRoi(o.roi, i, j, k)) {
        ++rep.unconvergedOutsideRoi;
        return;
      }
      std::ostringstream s;
      s << "inverting " << u.name() << ": neither the fixed point (" << p.fixedPointIterations
        << " iterations) nor Newton (" << p.newtonIterations << " iterations) converged at "
        << u.describeVoxel(i, j, k) << "; residual " << p.residual << " mm, tolerance "
        << o.toleranceVoxels * u.minSpacing() << " mm";
      throw NumericalError(s.str());
    }
    rep.maxResidualVoxels = std::max(rep.maxResidualVoxels, p.residual / u.minSpacing());
    if (p.newton) {
      ++rep.newtonVoxels;
      rep.maxNewtonIterations = std::max(rep.maxNewtonIterations, p.newtonIterations);
    } else {
      ++rep.fixedPointVoxels;
      rep.maxFixedPointIterations = std::max(rep.maxFixedPointIterations, p.fixedPointIterations);
      sumIter += p.fixedPointIterations;
    }
  });
  rep.meanFixedPointIterations = rep.fixedPointVoxels ? sumIter / double(rep.fixedPointVoxels) : 0;
  if (report) *report = rep;
  return v;
}

}  // namespace orosim::motion
