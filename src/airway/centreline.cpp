#include "src/airway/centreline.h"

#include <algorithm>

#include "src/core/error.h"
#include "src/core/log.h"
#include "src/core/surface_ops.h"

namespace orosim::airway {

using core::Vec3;

std::vector<Vec3> resamplePolyline(const std::vector<Vec3>& c, int n) {
  if (c.size() < 2 || n < 2) throw InputError("airway: resampling needs a polyline of 2 points and n >= 2");
  std::vector<double> s(c.size(), 0.0);
  for (std::size_t i = 1; i < c.size(); ++i) s[i] = s[i - 1] + (c[i] - c[i - 1]).norm();
  std::vector<Vec3> out;
  std::size_t k = 0;
  for (int j = 0; j < n; ++j) {
    const double target = s.back() * j / (n - 1);
    while (k + 2 < c.size() && s[k + 1] < target) ++k;
    const double t = s[k + 1] > s[k] ? std::clamp((target - s[k]) / (s[k + 1] - s[k]), 0.0, 1.0) : 0.0;
    out.push_back(c[k] + t * (c[k + 1] - c[k]));
  }
  out.front() = c.front();
  out.back() = c.back();
  return out;
}

namespace {

// n points evenly spaced (by chord length of the input) along the uniform Catmull-Rom
// spline through the points (ends duplicated): a circle sampled every h is followed to
// O(h^4), against O(h^2) for the polyline.
std::vector<Vec3> resampleSpline(const std::vector<Vec3>& c, int n) {
  if (c.size() < 3) return resamplePolyline(c, n);
  std::vector<double> s(c.size(), 0.0);
  for (std::size_t i = 1; i < c.size(); ++i) s[i] = s[i - 1] + (c[i] - c[i - 1]).norm();
  std::vector<Vec3> out;
  std::size_t k = 0;
  const std::size_t last = c.size() - 1;
  for (int j = 0; j < n; ++j) {
    const double target = s.back() * j / (n - 1);
    while (k + 1 < last && s[k + 1] < target) ++k;
    const double t = s[k + 1] > s[k] ? std::clamp((target - s[k]) / (s[k + 1] - s[k]), 0.0, 1.0) : 0.0;
    const Vec3 &p0 = c[k == 0 ? 0 : k - 1], &p1 = c[k], &p2 = c[k + 1], &p3 = c[std::min(k + 2, last)];
    const double t2 = t * t, t3 = t2 * t;
    out.push_back(0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 + (-p0 + 3 * p1 - 3 * p2 + p3) * t3));
  }
  out.front() = c.front();
  out.back() = c.back();
  return out;
}

void taubin(std::vector<Vec3>& p, int passes) {
  for (int it = 0; it < 2 * passes; ++it) {
    const double f = it % 2 == 0 ? 0.5 : -0.53;
    std::vector<Vec3> q = p;
    for (std::size_t i = 1; i + 1 < p.size(); ++i) q[i] = p[i] + f * (0.5 * (p[i - 1] + p[i + 1]) - p[i]);
    p.swap(q);
  }
}

}  // namespace

CentrelineFit reestimateCentreline(const core::TriMesh& surface, const std::vector<Vec3>& initial, const CentrelineOptions& o) {
  if (initial.size() < 2) throw InputError("airway: a centreline needs 2 points");
  if (o.planes < 2 || o.iterations < 0 || o.points < 0 || o.points == 1 || !(o.tolerance >= 0))
    throw InputError("airway: centreline options need planes >= 2, iterations >= 0, points 0 or >= 2, tolerance >= 0");
  const int np = o.points > 0 ? o.points : static_cast<int>(initial.size());
  const int orientation = core::enclosedVolume(surface) < 0 ? -1 : 1;
  CentrelineFit fit;
  fit.centreline = resamplePolyline(initial, np);
  for (int it = 0; it < o.iterations; ++it) {
    const std::vector<Plane> planes = centrelinePlanes(fit.centreline, o.planes);
    std::vector<Vec3> pts;
    if (o.keepEnds) pts.push_back(fit.centreline.front());
    int used = 0;
    for (const Plane& pl : planes) {
      const CrossSection cs = crossSection(surface, pl, orientation);
      if (cs.status != SectionStatus::Ok) continue;  // keep the old point's neighbours to carry it
      pts.push_back(cs.centroid);
      ++used;
    }
    if (o.keepEnds) pts.push_back(fit.centreline.back());
    fit.planesUsed = used;
    if (used < 2) {
      core::logWarn() << "airway: centreline re-estimation: only " << used << " of " << o.planes
                      << " planes cut the airway; the centreline is left as it was";
      break;
    }
    if (!o.keepEnds) {
      // Extend half a plane spacing beyond the first and last centroids.
      double len = 0;
      for (std::size_t i = 1; i < fit.centreline.size(); ++i) len += (fit.centreline[i] - fit.centreline[i - 1]).norm();
      const double h = 0.5 * len / o.planes;
      const Vec3 t0 = (pts[1] - pts[0]).normalized(), t1 = (pts[pts.size() - 1] - pts[pts.size() - 2]).normalized();
      pts.insert(pts.begin(), pts.front() - h * t0);
      pts.push_back(pts.back() + h * t1);
    }
    taubin(pts, o.smoothing);
    std::vector<Vec3> next = resampleSpline(pts, np);
    double change = 0;
    for (int i = 0; i < np; ++i) change = std::max(change, (next[i] - fit.centreline[i]).norm());
    fit.centreline.swap(next);
    fit.change.push_back(change);
    fit.iterations = it + 1;
    core::logDebug() << "airway: centreline iteration " << it + 1 << ": " << used << " planes, largest move " << change << " m";
    if (change <= o.tolerance) {
      fit.converged = true;
      break;
    }
  }
  return fit;
}

}  // namespace orosim::airway
