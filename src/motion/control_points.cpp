#include "src/motion/control_points.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "src/core/error.h"

namespace orosim::motion {

std::vector<int> farthestPointSample(const std::vector<Vec3>& c, int count, double minSpacing, const std::string& what) {
  if (count < 1) throw InputError(what + ": asked for " + std::to_string(count) + " control points; expected >= 1");
  if (int(c.size()) < count)
    throw InputError(what + ": " + std::to_string(c.size()) + " candidate positions for " + std::to_string(count) +
                     " control points");
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : c) mean += p;
  mean /= double(c.size());
  int first = 0;
  for (int i = 1; i < int(c.size()); ++i)
    if ((c[i] - mean).squaredNorm() < (c[first] - mean).squaredNorm()) first = i;
  std::vector<int> out{first};
  std::vector<double> d(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) d[i] = (c[i] - c[first]).norm();
  while (int(out.size()) < count) {
    int best = 0;
    for (int i = 1; i < int(c.size()); ++i)
      if (d[i] > d[best]) best = i;
    if (!(d[best] > 0) || d[best] < minSpacing) {
      char buf[160];
      std::snprintf(buf, sizeof buf, ": only %zu of %zu candidates are at least %g apart; %d control points asked for",
                    out.size(), c.size(), minSpacing, count);
      throw InputError(what + buf);
    }
    out.push_back(best);
    for (std::size_t i = 0; i < c.size(); ++i) d[i] = std::min(d[i], (c[i] - c[best]).norm());
  }
  return out;
}

double minPairDistance(const std::vector<ControlPoint>& p) {
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) m = std::min(m, (p[i].position - p[j].position).norm());
  return m;
}

namespace {
// The picked candidates named prefix01, prefix02, ...; element ids when given.
std::vector<ControlPoint> namedPoints(const std::string& prefix, const std::vector<Vec3>& cand,
                                      const std::vector<int>& pick, const std::vector<int>& element) {
  std::vector<ControlPoint> out;
  for (std::size_t i = 0; i < pick.size(); ++i) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%02d", int(i) + 1);
    out.push_back({prefix + buf, cand[pick[i]], element.empty() ? -1 : element[pick[i]]});
  }
  return out;
}
}  // namespace

std::vector<ControlPoint> selectTongueControlPoints(const core::VolumeMesh& tongue, const TongueControlPointOptions& o,
                                                    const std::string& what) {
  if (o.lateralAxis < 0 || o.lateralAxis > 2)
    throw InputError(what + ": lateral axis " + std::to_string(o.lateralAxis) + "; expected 0, 1 or 2");
  std::vector<Vec3> cand;
  std::vector<int> element;
  for (std::size_t e = 0; e < tongue.numCells(); ++e) {
    const core::Cell& cell = tongue.cells[e];
    const int nc = cell.type == core::CellType::Tet10 ? 4 : cell.size();  // corner nodes
    Vec3 m = Vec3::Zero();
    for (int a = 0; a < nc; ++a) m += tongue.nodes.at(cell[a]);
    m /= nc;
    const double lat = m[o.lateralAxis];
    if ((o.side == TongueSide::Left && !(lat > 0)) || (o.side == TongueSide::Right && !(lat < 0))) continue;
    cand.push_back(m);
    element.push_back(int(e));
  }
  return namedPoints(o.prefix, cand, farthestPointSample(cand, o.count, o.minSpacing, what), element);
}

std::vector<ControlPoint> selectJawControlPoints(const core::TriMesh& mandible, const JawControlPointOptions& o,
                                                 const std::string& what) {
  if (o.anteriorAxis < 0 || o.anteriorAxis > 2)
    throw InputError(what + ": anterior axis " + std::to_string(o.anteriorAxis) + "; expected 0, 1 or 2");
  if (mandible.vertices.empty()) throw InputError(what + ": the mandible surface has no vertices");
  double front = -std::numeric_limits<double>::infinity();
  for (const Vec3& v : mandible.vertices) front = std::max(front, v[o.anteriorAxis]);
  std::vector<Vec3> cand;
  for (const Vec3& v : mandible.vertices)
    if (v[o.anteriorAxis] >= front - o.anteriorDepth) cand.push_back(v);
  return namedPoints(o.prefix, cand, farthestPointSample(cand, o.count, o.minSpacing, what), {});
}

}  // namespace orosim::motion
