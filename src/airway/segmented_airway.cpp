#include "src/airway/segmented_airway.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <queue>

#include "src/core/closest_point.h"
#include "src/core/error.h"
#include "src/core/log.h"
#include "src/core/surface_ops.h"

namespace orosim::airway {

using core::Vec3;

CentrelineOptions SegmentedAirwayOptions::defaultRefine() {
  CentrelineOptions o;
  o.planes = 40;
  o.iterations = 8;
  o.tolerance = 1e-6;
  o.smoothing = 1;
  o.keepEnds = true;  // (the geodesic ends; walkToEnd then finds the caps)
  return o;
}

std::vector<double> SegmentedAreaFunction::areas() const {
  std::vector<double> a;
  for (const CrossSection& c : sections) a.push_back(c.area);
  return a;
}

namespace {

struct Graph {
  std::vector<std::vector<std::pair<int, double>>> adj;
  void edge(int a, int b, double w) {
    adj[a].push_back({b, w});
    adj[b].push_back({a, w});
  }
};

std::vector<double> dijkstra(const Graph& g, int source) {
  std::vector<double> d(g.adj.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  d[source] = 0;
  q.push({0, source});
  while (!q.empty()) {
    const auto [dist, v] = q.top();
    q.pop();
    if (dist > d[v]) continue;
    for (const auto& [u, w] : g.adj[v])
      if (dist + w < d[u]) {
        d[u] = dist + w;
        q.push({d[u], u});
      }
  }
  return d;
}

int farthest(const std::vector<double>& d) {
  int best = -1;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (std::isfinite(d[i]) && (best < 0 || d[i] > d[best])) best = static_cast<int>(i);
  return best;
}

int findRoot(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

// Edge graph of the surface; pieces joined by one bridge edge each (to the nearest vertex of
// the rest, found with a triangle tree of the rest). Returns the number of pieces.
int buildGraph(const core::TriMesh& m, Graph& g) {
  const int n = static_cast<int>(m.vertices.size());
  g.adj.assign(n, {});
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> used(n, 0);
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3];
      used[a] = used[b] = 1;
      g.edge(a, b, (m.vertices[a] - m.vertices[b]).norm());  // (an edge shared by two faces twice: harmless)
      parent[findRoot(parent, a)] = findRoot(parent, b);
    }
  std::vector<int> roots;
  for (int v = 0; v < n; ++v)
    if (used[v] && findRoot(parent, v) == v) roots.push_back(v);
  const int pieces = static_cast<int>(roots.size());
  // Join pieces one at a time to the growing main piece (the first), nearest first.
  for (int round = 1; round < pieces; ++round) {
    const int main = findRoot(parent, roots[0]);
    core::TriMesh rest;
    rest.vertices = m.vertices;
    for (const auto& f : m.faces)
      if (findRoot(parent, f[0]) == main) rest.faces.push_back(f);
    const core::TriangleTree tree(rest);
    double best = std::numeric_limits<double>::infinity();
    int bv = -1, bu = -1;
    for (int v = 0; v < n; ++v) {
      if (!used[v] || findRoot(parent, v) == main) continue;
      const core::TriangleTree::Hit h = tree.nearest(m.vertices[v]);
      if (h.face >= 0 && h.distance < best) {
        best = h.distance;
        bv = v;
        const auto& f = rest.faces[h.face];
        bu = f[0];
        for (int k = 1; k < 3; ++k)
          if ((m.vertices[f[k]] - h.point).norm() < (m.vertices[bu] - h.point).norm()) bu = f[k];
      }
    }
    if (bv < 0) break;
    g.edge(bv, bu, (m.vertices[bv] - m.vertices[bu]).norm());
    parent[findRoot(parent, bv)] = main;
  }
  return pieces;
}

double polylineLength(const std::vector<Vec3>& c) {
  double L = 0;
  for (std::size_t i = 1; i < c.size(); ++i) L += (c[i] - c[i - 1]).norm();
  return L;
}

// Where the ray from `from` away from `inner` first leaves the surface (`fallback` if never).
Vec3 exitPoint(const core::TriMesh& m, const Vec3& from, const Vec3& inner, const Vec3& fallback) {
  const Vec3 d = (from - inner).normalized();
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : m.faces) {
    const Vec3 &p0 = m.vertices[f[0]], e1 = m.vertices[f[1]] - p0, e2 = m.vertices[f[2]] - p0;
    const Vec3 q = d.cross(e2);
    const double det = e1.dot(q);
    if (std::abs(det) < 1e-300) continue;
    const Vec3 r = from - p0;
    const double u = r.dot(q) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 rr = r.cross(e1);
    const double v = d.dot(rr) / det;
    if (v < 0 || u + v > 1) continue;
    const double t = e2.dot(rr) / det;
    if (t > 0 && t < best) best = t;
  }
  return std::isfinite(best) ? Vec3(from + best * d) : fallback;
}

// Follows the tube from `inner` through `edge` to its end: planes orthogonal to the current
// direction a third of the section's equivalent radius apart, each section's centroid the
// next point, until a plane no longer cuts a section around its point (past the cap); the
// end is where the last direction leaves the surface. Returns the points after `edge`.
std::vector<Vec3> walkToEnd(const core::TriMesh& m, int orientation, Vec3 inner, Vec3 edge) {
  std::vector<Vec3> out;
  for (int it = 0; it < 10000; ++it) {
    const Vec3 t = (edge - inner).normalized();
    const CrossSection here = crossSection(m, {edge, t}, orientation);
    const double r = here.area > 0 ? std::sqrt(here.area / M_PI) : (edge - inner).norm();
    const CrossSection next = crossSection(m, {edge + r / 3 * t, t}, orientation);
    // Past the cap: the end is near.
    // (A section that loses half its area in a third of a radius is a cut into the cap.)
    if (next.status != SectionStatus::Ok || !next.pointInside || next.area < 0.5 * here.area) break;
    inner = edge;
    edge = next.centroid;
    out.push_back(edge);
  }
  out.push_back(exitPoint(m, edge, inner, edge));
  return out;
}

}  // namespace

std::vector<Vec3> geodesicCentreline(const core::TriMesh& m, const SegmentedAirwayOptions& o, int* components) {
  if (m.faces.empty()) throw InputError("airway: a segmented airway surface without faces");
  if (o.rings < 2 || o.points < 2 || o.planes < 1) throw InputError("airway: segmented area function needs rings >= 2, points >= 2, planes >= 1");
  Graph g;
  const int pieces = buildGraph(m, g);
  if (components) *components = pieces;
  const int start = m.faces.front()[0];
  const int a = farthest(dijkstra(g, start));
  const std::vector<double> da = dijkstra(g, a);
  const int b = farthest(da);
  const std::vector<double> db = dijkstra(g, b);
  if (a == b || !(da[b] > 0)) throw InputError("airway: the segmented airway surface has no extent");
  // Vertex areas (a third of each adjacent face) weight the bin centroids: the centroid of a
  // ring of surface, not of its vertices' density.
  std::vector<double> va(m.vertices.size(), 0.0);
  for (const auto& f : m.faces) {
    const double A = 0.5 * (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]).norm();
    for (int k = 0; k < 3; ++k) va[f[k]] += A / 3;
  }
  std::vector<Vec3> sum(o.rings, Vec3::Zero());
  std::vector<double> w(o.rings, 0.0);
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    if (!(va[v] > 0) || !std::isfinite(da[v]) || !std::isfinite(db[v])) continue;
    const double t = da[v] / (da[v] + db[v]);
    const int k = std::min(o.rings - 1, static_cast<int>(t * o.rings));
    sum[k] += va[v] * m.vertices[v];
    w[k] += va[v];
  }
  // The geodesic ends are extreme points of the end caps (often on a rim), and the rings
  // near them are tilted around them: keep the bins of the middle 80 % and end the
  // centreline where the tangent of the outer kept ones leaves the surface (the caps).
  std::vector<Vec3> mid;
  for (int k = 0; k < o.rings; ++k) {
    const double tc = (k + 0.5) / o.rings;
    if (w[k] > 0 && (o.rings < 10 || (tc > 0.1 && tc < 0.9))) mid.push_back(sum[k] / w[k]);
  }
  std::vector<Vec3> c;
  if (mid.size() >= 3) {
    c.push_back(exitPoint(m, mid.front(), mid[2], m.vertices[a]));
    c.insert(c.end(), mid.begin(), mid.end());
    c.push_back(exitPoint(m, mid.back(), mid[mid.size() - 3], m.vertices[b]));
  } else {
    c = {m.vertices[a]};
    c.insert(c.end(), mid.begin(), mid.end());
    c.push_back(m.vertices[b]);
  }
  if ((c.back() - c.front()).dot(o.lipsDirection) > 0) std::reverse(c.begin(), c.end());
  return resamplePolyline(c, o.points);
}

SegmentedAreaFunction segmentedAreaFunction(const core::TriMesh& m, const SegmentedAirwayOptions& o) {
  SegmentedAreaFunction r;
  const std::vector<Vec3> first = geodesicCentreline(m, o, &r.components);
  CentrelineOptions ro = o.refine;
  ro.points = o.points;
  r.fit = reestimateCentreline(m, first, ro);
  r.centreline = r.fit.centreline;
  {
    // The ends: the middle 60 % of the refined centreline is kept, and each end is followed
    // section by section to its cap (walkToEnd); a last refinement with the ends fixed.
    const std::vector<Vec3> mid = resamplePolyline(r.centreline, 41);
    const int orientation = core::enclosedVolume(m) < 0 ? -1 : 1;
    std::vector<Vec3> front = walkToEnd(m, orientation, mid[9], mid[8]), back = walkToEnd(m, orientation, mid[31], mid[32]);
    std::vector<Vec3> c(front.rbegin(), front.rend());
    c.insert(c.end(), mid.begin() + 8, mid.begin() + 33);
    c.insert(c.end(), back.begin(), back.end());
    CentrelineOptions last = ro;
    last.keepEnds = true;
    last.iterations = 3;
    const CentrelineFit f2 = reestimateCentreline(m, resamplePolyline(c, o.points), last);
    r.centreline = f2.centreline;
    r.fit.iterations += f2.iterations;
    r.fit.change.insert(r.fit.change.end(), f2.change.begin(), f2.change.end());
    r.fit.converged = f2.converged;
    r.fit.planesUsed = f2.planesUsed;
  }
  r.length = polylineLength(r.centreline);
  r.planes = centrelinePlanes(r.centreline, o.planes);
  r.sections = crossSections(m, r.planes);
  if (r.components > 1)
    core::logInfo() << "airway: the segmented surface has " << r.components << " pieces (closed or with bubbles); bridged for its centreline";
  return r;
}

}  // namespace orosim::airway
