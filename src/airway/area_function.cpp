#include "src/airway/area_function.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "src/core/error.h"
#include "src/core/log.h"
#include "src/core/surface_ops.h"

namespace orosim::airway {

using core::Vec3;
using V2 = Eigen::Vector2d;

namespace {

double cross2(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Shoelace area and first moments of a closed polygon.
void polygonMoments(const std::vector<V2>& P, double& area, V2& moment) {
  area = 0;
  moment.setZero();
  for (std::size_t i = 0; i < P.size(); ++i) {
    const V2 &a = P[i], &b = P[(i + 1) % P.size()];
    const double c = cross2(a, b);
    area += 0.5 * c;
    moment += (a + b) * c / 6.0;
  }
}

// Winding number of the closed polygon about the origin (crossings of the ray along +x).
int windingAboutOrigin(const std::vector<V2>& P) {
  int w = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const V2 &a = P[i], &b = P[(i + 1) % P.size()];
    if ((a.y() > 0) != (b.y() > 0)) {
      const double x = a.x() + (0 - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (x > 0) w += (b.y() > a.y()) ? 1 : -1;
    }
  }
  return w;
}

bool properIntersection(const V2& a, const V2& b, const V2& c, const V2& d, V2& x) {
  const double o1 = cross2(b - a, c - a), o2 = cross2(b - a, d - a), o3 = cross2(d - c, a - c), o4 = cross2(d - c, b - c);
  if (!((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) || !((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return false;
  x = c + (d - c) * (o1 / (o1 - o2));
  return true;
}

// Splits a closed polygon at its self-crossings into simple loops (each crossing cuts it
// into two loops, recursively).
void splitSelfCrossings(const std::vector<V2>& P, std::vector<std::vector<V2>>& out, int depth = 0) {
  const std::size_t n = P.size();
  if (depth < 64)
    for (std::size_t i = 0; i + 2 < n; ++i)
      for (std::size_t j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
        V2 x;
        if (!properIntersection(P[i], P[i + 1], P[j], P[(j + 1) % n], x)) continue;
        std::vector<V2> A{x}, B{x};
        for (std::size_t k = i + 1; k <= j; ++k) A.push_back(P[k]);
        for (std::size_t k = j + 1; k < n; ++k) B.push_back(P[k]);
        for (std::size_t k = 0; k <= i; ++k) B.push_back(P[k]);
        splitSelfCrossings(A, out, depth + 1);
        splitSelfCrossings(B, out, depth + 1);
        return;
      }
  out.push_back(P);
}

bool insidePolygon(const std::vector<V2>& P, const V2& q) {
  std::vector<V2> shifted(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) shifted[i] = P[i] - q;
  return windingAboutOrigin(shifted) != 0;
}

}  // namespace

const char* sectionStatusName(SectionStatus s) {
  switch (s) {
    case SectionStatus::Ok: return "ok";
    case SectionStatus::Closed: return "closed";
    case SectionStatus::Missed: return "missed";
  }
  return "?";
}

CrossSection crossSection(const core::TriMesh& m, const Plane& pl, int orientation) {
  const Vec3 n = pl.normal.normalized();
  if (orientation == 0) orientation = core::enclosedVolume(m) < 0 ? -1 : 1;
  // In-plane axes (u, v, n right-handed).
  const Vec3 u = (std::abs(n[0]) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized(), v = n.cross(u);
  std::vector<double> d(m.vertices.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    d[i] = (m.vertices[i] - pl.point).dot(n);
    if (d[i] == 0) d[i] = 1e-15;  // keep every vertex strictly on one side
  }
  // Each triangle crossing the plane gives one segment between two edge points; edge points
  // are keyed by their (sorted) vertex pair so that segments chain into closed loops.
  using Key = std::pair<int, int>;
  std::map<Key, Key> next;  // segment start -> end, oriented by the triangle winding
  std::map<Key, V2> where;
  auto point = [&](int a, int b) {
    const Key k{std::min(a, b), std::max(a, b)};
    if (!where.count(k)) {
      const double t = d[a] / (d[a] - d[b]);
      const Vec3 p = m.vertices[a] + t * (m.vertices[b] - m.vertices[a]) - pl.point;
      where[k] = V2(p.dot(u), p.dot(v));
    }
    return k;
  };
  for (const auto& f : m.faces) {
    int neg = 0;
    for (int k = 0; k < 3; ++k) neg += d[f[k]] < 0;
    if (neg == 0 || neg == 3) continue;
    // The lone vertex and the two edges through it.
    int lone = 0;
    for (int k = 0; k < 3; ++k)
      if ((d[f[k]] < 0) == (neg == 1)) lone = k;
    const int a = f[lone], b = f[(lone + 1) % 3], c = f[(lone + 2) % 3];
    Key p = point(a, b), q = point(a, c);
    if (neg == 2) std::swap(p, q);  // consistent orientation of the loops
    next[p] = q;
  }
  // Chain segments into loops. With this chaining an outward surface gives loops clockwise
  // about n (the air region to their right), so `sign` makes air positive.
  const double sign = -orientation;
  std::vector<std::vector<V2>> loops;
  CrossSection cs;
  while (!next.empty()) {
    const Key start = next.begin()->first;
    Key k = start;
    std::vector<V2> P;
    bool closed = false;
    for (std::size_t guard = 0; guard <= where.size(); ++guard) {
      auto it = next.find(k);
      if (it == next.end()) break;
      P.push_back(where.at(k));
      const Key nk = it->second;
      next.erase(it);
      k = nk;
      if (k == start) {
        closed = true;
        break;
      }
    }
    if (!closed) {
      ++cs.openChains;
      continue;
    }
    if (sign < 0) std::reverse(P.begin(), P.end());
    loops.push_back(std::move(P));
  }
  // The loops of this section: those around the plane point, or, when none is (the walls
  // have moved past the centreline, e.g. a closing constriction), the nearest loop if it is
  // closer to the point than its own size. Their positive simple pieces count; holes
  // (negative simple loops) inside a counted piece are subtracted.
  std::vector<int> chosen;
  for (std::size_t i = 0; i < loops.size(); ++i)
    if (windingAboutOrigin(loops[i]) != 0) chosen.push_back(static_cast<int>(i));
  cs.pointInside = !chosen.empty();
  if (chosen.empty()) {
    double best = std::numeric_limits<double>::infinity();
    int bi = -1;
    for (std::size_t i = 0; i < loops.size(); ++i) {
      const auto& P = loops[i];
      Eigen::AlignedBox2d box;
      double dmin = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < P.size(); ++k) {
        box.extend(P[k]);
        const V2 &a = P[k], &b = P[(k + 1) % P.size()];
        const double t = (b - a).squaredNorm() > 0 ? std::clamp(-a.dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0) : 0.0;
        dmin = std::min(dmin, (a + t * (b - a)).norm());
      }
      if (dmin < box.diagonal().norm() && dmin < best) {
        best = dmin;
        bi = static_cast<int>(i);
      }
    }
    if (bi >= 0) chosen.push_back(bi);
  }
  double area = 0;
  V2 moment = V2::Zero();
  std::vector<std::vector<V2>> counted;
  std::vector<const std::vector<V2>*> holes;
  for (std::size_t i = 0; i < loops.size(); ++i) {
    const auto& P = loops[i];
    const bool isChosen = std::find(chosen.begin(), chosen.end(), static_cast<int>(i)) != chosen.end();
    std::vector<std::vector<V2>> pieces;
    splitSelfCrossings(P, pieces);
    if (pieces.size() == 1) {
      double a;
      V2 mo;
      polygonMoments(P, a, mo);
      if (a < 0) {
        if (isChosen) ++cs.contours;  // wholly inverted: counts 0
        else holes.push_back(&P);
        continue;
      }
    }
    if (!isChosen) continue;  // elsewhere in the plane
    ++cs.contours;
    for (auto& q : pieces) {
      double a;
      V2 mo;
      polygonMoments(q, a, mo);
      if (a <= 0) continue;  // inverted lobe
      area += a;
      moment += mo;
      ++cs.pieces;
      counted.push_back(std::move(q));
    }
  }
  for (const auto* H : holes)
    for (const auto& C : counted)
      if (insidePolygon(C, H->front())) {
        double a;
        V2 mo;
        polygonMoments(*H, a, mo);
        area += a;
        moment += mo;
        break;
      }
  cs.centroid = pl.point;
  if (area > 0) {
    cs.area = area;
    const V2 c = moment / area;
    cs.centroid = pl.point + c.x() * u + c.y() * v;
    cs.status = SectionStatus::Ok;
  } else {
    cs.status = cs.contours > 0 ? SectionStatus::Closed : SectionStatus::Missed;
  }
  return cs;
}

double crossSectionArea(const core::TriMesh& surface, const Plane& plane) { return crossSection(surface, plane).area; }

std::vector<Plane> centrelinePlanes(const std::vector<Vec3>& c, int n) {
  if (c.size() < 2 || n < 1) throw InputError("airway: a centreline needs 2 points and at least 1 plane");
  std::vector<double> s(c.size(), 0.0);
  for (std::size_t i = 1; i < c.size(); ++i) s[i] = s[i - 1] + (c[i] - c[i - 1]).norm();
  if (!(s.back() > 0)) throw InputError("airway: the centreline has zero length");
  std::vector<Plane> out;
  std::size_t k = 0;
  for (int j = 0; j < n; ++j) {
    const double target = s.back() * (j + 0.5) / n;
    while (k + 2 < c.size() && s[k + 1] < target) ++k;
    const double t = s[k + 1] > s[k] ? (target - s[k]) / (s[k + 1] - s[k]) : 0.0;
    const Vec3 p = c[k] + t * (c[k + 1] - c[k]);
    const std::size_t lo = k == 0 ? 0 : k - 1, hi = std::min(k + 2, c.size() - 1);
    out.push_back({p, (c[hi] - c[lo]).normalized()});
  }
  return out;
}

std::vector<CrossSection> crossSections(const core::TriMesh& surface, const std::vector<Plane>& planes) {
  const int orientation = core::enclosedVolume(surface) < 0 ? -1 : 1;
  std::vector<CrossSection> out;
  for (std::size_t j = 0; j < planes.size(); ++j) {
    out.push_back(crossSection(surface, planes[j], orientation));
    const CrossSection& c = out.back();
    const Vec3& p = planes[j].point;
    if (c.status == SectionStatus::Missed)
      core::logWarn() << "airway: plane " << j + 1 << " at (" << p[0] << ", " << p[1] << ", " << p[2]
                      << ") m misses the airway (no closed contour around the centreline); area 0";
    else if (c.status == SectionStatus::Closed)
      core::logDebug() << "airway: plane " << j + 1 << ": the airway is closed (inverted contour); area 0";
    else if (!c.pointInside)
      core::logDebug() << "airway: plane " << j + 1 << ": the centreline lies outside the section (nearest contour used)";
    if (c.openChains > 0)
      core::logWarn() << "airway: plane " << j + 1 << ": " << c.openChains << " open contour(s) left out (the surface is not closed there)";
  }
  return out;
}

std::vector<CrossSection> crossSections(const core::TriMesh& surface, const std::vector<Vec3>& centreline, int n) {
  return crossSections(surface, centrelinePlanes(centreline, n));
}

std::vector<double> areaFunction(const core::TriMesh& surface, const std::vector<Vec3>& centreline, int n) {
  std::vector<double> a;
  for (const CrossSection& c : crossSections(surface, centreline, n)) a.push_back(c.area);
  return a;
}

}  // namespace orosim::airway
