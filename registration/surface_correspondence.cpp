#include "registration/surface_correspondence.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "src/core/error.h"
#include "src/core/surface_ops.h"

namespace orosim::registration {

using core::Vec3;

std::vector<Vec3> faceNormals(const core::TriMesh& m) {
  std::vector<Vec3> n(m.faces.size(), Vec3::Zero());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const auto& t = m.faces[f];
    const Vec3 c = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    if (c.norm() > 0) n[f] = c.normalized();
  }
  return n;
}

std::vector<Vec3> vertexNormals(const core::TriMesh& m) {
  std::vector<Vec3> n(m.vertices.size(), Vec3::Zero());
  for (const auto& t : m.faces) {
    const Vec3 c = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);  // 2 area n
    for (int k = 0; k < 3; ++k) n[t[k]] += c;
  }
  for (Vec3& v : n)
    if (v.norm() > 0) v.normalize();
  return n;
}

void requireOutward(const core::TriMesh& m, const std::string& what) {
  m.validate(what);
  if (m.faces.empty()) throw InputError(what + ": expected a triangle surface, got no faces");
  if (!core::surfaceTopology(m).watertight()) return;  // an open surface has no inside to check
  const double v = core::enclosedVolume(m);
  if (!(v > 0))
    throw InputError(what + ": a closed surface oriented inward (enclosed volume " + std::to_string(v) +
                     "); expected faces counter-clockwise seen from outside");
}

TargetSurface::TargetSurface(const core::TriMesh& target) : mesh_(target) {
  requireOutward(target, "registration target surface");
  tree_ = core::TriangleTree(mesh_);
  vertexNormals_ = registration::vertexNormals(mesh_);
  faceNormals_ = registration::faceNormals(mesh_);
}

namespace {

// Barycentric coordinates of q (on or near triangle abc).
Vec3 barycentric(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v0 = b - a, v1 = c - a, v2 = q - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  if (!(den > 0)) return Vec3(1, 0, 0);
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return Vec3(1 - v - w, v, w);
}

double median(std::vector<double> d) {
  if (d.empty()) return 0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace

std::vector<SurfaceConstraint> findCorrespondences(const core::TriMesh& current, const TargetSurface& target,
                                                   const CorrespondenceOptions& o, CorrespondenceStats* stats) {
  if (current.faces.empty()) throw InputError("ICP template surface: expected a triangle surface, got no faces");
  CorrespondenceStats st;
  double floor = o.rejectFloor;
  if (floor < 0) {
    double sum = 0;
    for (const auto& f : current.faces)
      for (int k = 0; k < 3; ++k) sum += (current.vertices[f[k]] - current.vertices[f[(k + 1) % 3]]).norm();
    floor = 2 * sum / (3.0 * static_cast<double>(current.faces.size()));
  }
  const double cosMax = o.maxNormalAngleDeg >= 180 ? -2.0 : std::cos(o.maxNormalAngleDeg * 3.14159265358979323846 / 180);
  const std::vector<Vec3> tn = vertexNormals(current), tf = faceNormals(current);

  struct Candidate {
    SurfaceConstraint c;
    double d;
    double cosAngle;
  };
  std::vector<Candidate> fwd, bwd;
  fwd.reserve(current.vertices.size());
  for (std::size_t i = 0; i < current.vertices.size(); ++i) {
    const auto h = target.tree().nearest(current.vertices[i]);
    SurfaceConstraint c;
    c.v = {static_cast<int>(i), static_cast<int>(i), static_cast<int>(i)};
    c.b = Vec3(1, 0, 0);
    c.target = h.point;
    c.normal = target.faceNormals()[h.face];
    fwd.push_back({c, h.distance, c.normal.dot(tn[i])});
  }
  if (o.symmetric) {
    const core::TriangleTree tree(current);
    const std::size_t nt = target.mesh().vertices.size();
    std::size_t stride = 1;
    if (o.maxBackwardPerVertex > 0) {
      const double cap = o.maxBackwardPerVertex * static_cast<double>(current.vertices.size());
      if (static_cast<double>(nt) > cap) stride = static_cast<std::size_t>(std::ceil(static_cast<double>(nt) / cap));
    }
    bwd.reserve(nt / stride + 1);
    for (std::size_t j = 0; j < nt; j += stride) {
      const Vec3& q = target.mesh().vertices[j];
      const auto h = tree.nearest(q);
      const auto& f = current.faces[h.face];
      SurfaceConstraint c;
      c.v = f;
      c.b = barycentric(h.point, current.vertices[f[0]], current.vertices[f[1]], current.vertices[f[2]]);
      c.target = q;
      c.normal = target.vertexNormals()[j];
      bwd.push_back({c, h.distance, c.normal.dot(tf[h.face])});
    }
  }
  std::vector<SurfaceConstraint> out;
  out.reserve(fwd.size() + bwd.size());
  const auto keep = [&](const std::vector<Candidate>& cands, int& kept, double& med, double& mean) {
    std::vector<double> d(cands.size());
    for (std::size_t k = 0; k < cands.size(); ++k) d[k] = cands[k].d;
    med = median(d);
    const double limit = o.rejectFactor > 0 ? std::max(o.rejectFactor * med, floor) : std::numeric_limits<double>::infinity();
    for (const Candidate& c : cands) {
      if (c.d > limit) {
        ++st.rejectedDistance;
      } else if (c.cosAngle < cosMax) {
        ++st.rejectedNormal;
      } else {
        out.push_back(c.c);
        ++kept;
        mean += c.d;
      }
    }
    if (kept > 0) mean /= kept;
  };
  keep(fwd, st.forward, st.medianForward, st.meanForward);
  keep(bwd, st.backward, st.medianBackward, st.meanBackward);
  if (stats) *stats = st;
  return out;
}

}  // namespace orosim::registration
