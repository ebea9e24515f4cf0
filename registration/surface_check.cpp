#include "registration/surface_check.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "src/core/error.h"
#include "src/core/surface_ops.h"

namespace orosim::registration {

using core::Vec3;

std::vector<std::vector<int>> boundaryLoops(const core::TriMesh& m) {
  // Directed edges used once (their reverse unused) are boundary edges; a face's edge a->b
  // leaves the hole on its right, so the loop is followed along a->b.
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
  std::multimap<int, int> next;  // a -> b for boundary edges
  for (const auto& [e, n] : directed)
    if (!directed.count({e.second, e.first})) next.emplace(e.first, e.second);
  std::vector<std::vector<int>> loops;
  while (!next.empty()) {
    auto it = next.begin();
    const int start = it->first;
    std::vector<int> loop{start};
    int cur = it->second;
    next.erase(it);
    while (cur != start) {
      loop.push_back(cur);
      auto jt = next.find(cur);
      if (jt == next.end()) break;  // not a closed loop (non-manifold boundary): reported by the caller
      cur = jt->second;
      next.erase(jt);
    }
    loops.push_back(loop);
  }
  return loops;
}

int fillHoles(core::TriMesh& m, const std::vector<std::vector<int>>& loops) {
  int n = 0;
  for (const auto& loop : loops) {
    if (loop.size() < 3) continue;
    Vec3 c = Vec3::Zero();
    for (int v : loop) c += m.vertices[v];
    c /= static_cast<double>(loop.size());
    const int ci = static_cast<int>(m.vertices.size());
    m.vertices.push_back(c);
    // Loop edge a->b is used by an existing face as a->b, so the new face uses b->a.
    for (std::size_t k = 0; k < loop.size(); ++k) m.faces.push_back({loop[(k + 1) % loop.size()], loop[k], ci});
    ++n;
  }
  return n;
}

namespace {

double referencedDiagonal(const core::TriMesh& m) {
  Eigen::AlignedBox3d b;
  for (const auto& f : m.faces)
    for (int v : f) b.extend(m.vertices[v]);
  return b.isEmpty() ? 0.0 : b.diagonal().norm();
}

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

}  // namespace

SurfaceCheckResult checkSpeakerSurface(const core::TriMesh& surface, const std::string& file, const std::string& component,
                                       double referenceDiagonal, const SurfaceCheckOptions& o) {
  const std::string where = file + ": surface '" + component + "'";
  surface.validate(where);
  if (surface.faces.empty()) throw InputError(where + " has no faces; expected a triangle surface");
  SurfaceCheckResult r;
  r.surface = surface;
  const double diag = referencedDiagonal(surface);
  if (referenceDiagonal > 0) {
    const double ratio = diag / referenceDiagonal;
    if (!(ratio >= o.minSizeRatio && ratio <= o.maxSizeRatio)) {
      std::string hint;
      if (ratio > 300) hint = " (1000x: micrometres?)";
      else if (ratio > 5 && ratio < 20) hint = " (10x: the wrong unit?)";
      else if (ratio < 3e-3) hint = " (1/1000: metres?)";
      else if (ratio < 0.2 && ratio > 0.05) hint = " (1/10: centimetres?)";
      throw InputError(where + " has a bounding-box diagonal of " + fmt(diag) + " mm, " + fmt(ratio) +
                       " times the template's " + fmt(referenceDiagonal) + " mm" + hint + "; expected " + fmt(o.minSizeRatio) +
                       "-" + fmt(o.maxSizeRatio) + " times, in millimetres");
    }
  }
  const core::SurfaceTopology t = core::surfaceTopology(surface);
  if (t.nonManifoldEdges > 0)
    throw InputError(where + " has " + std::to_string(t.nonManifoldEdges) +
                     " non-manifold edges (used by more than two faces); expected a 2-manifold surface");
  if (!t.consistentlyOriented())
    throw InputError(where + " has " + std::to_string(t.inconsistentEdges) +
                     " edges where neighbouring faces disagree in orientation; expected consistently oriented faces");
  if (o.mustBeClosed && t.boundaryEdges > 0) {
    const std::vector<std::vector<int>> loops = boundaryLoops(surface);
    std::size_t largest = 0;
    double largestPerimeter = 0;
    for (const auto& l : loops) {
      double per = 0;
      for (std::size_t k = 0; k < l.size(); ++k) per += (surface.vertices[l[k]] - surface.vertices[l[(k + 1) % l.size()]]).norm();
      largest = std::max(largest, l.size());
      largestPerimeter = std::max(largestPerimeter, per);
    }
    const bool small = largest <= static_cast<std::size_t>(o.maxHoleEdges) && largestPerimeter <= o.maxHoleFraction * diag;
    if (!small)
      throw InputError(where + " is open: " + std::to_string(t.boundaryEdges) + " boundary edges in " +
                       std::to_string(loops.size()) + " holes, the largest with " + std::to_string(largest) +
                       " edges and a perimeter of " + fmt(largestPerimeter) + " mm; expected a closed surface (holes of up to " +
                       std::to_string(o.maxHoleEdges) + " edges and " + fmt(o.maxHoleFraction * diag) +
                       " mm perimeter are filled)");
    r.holesFilled = fillHoles(r.surface, loops);
    const core::SurfaceTopology t2 = core::surfaceTopology(r.surface);
    if (!t2.watertight() || !t2.consistentlyOriented())
      throw InputError(where + ": filling its " + std::to_string(loops.size()) +
                       " holes did not give a closed, consistently oriented surface; expected a closed surface");
    r.warnings.push_back(where + ": filled " + std::to_string(r.holesFilled) + " small hole(s) (" +
                         std::to_string(t.boundaryEdges) + " boundary edges, largest perimeter " + fmt(largestPerimeter) +
                         " mm)");
  }
  if (o.mustBeClosed && core::enclosedVolume(r.surface) < 0) {
    for (auto& f : r.surface.faces) std::swap(f[1], f[2]);
    r.flipped = true;
    r.warnings.push_back(where + " was oriented inward; its faces were turned outward");
  }
  return r;
}

}  // namespace orosim::registration
