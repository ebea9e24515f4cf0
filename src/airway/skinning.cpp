#include "src/airway/skinning.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "src/core/error.h"
#include "src/core/text_input.h"

namespace orosim::airway {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

SkinMesh::SkinMesh(core::TriMesh rest) : rest_(std::move(rest)), current_(rest_) {
  rest_.validate("skin mesh");
  influences_.resize(rest_.vertices.size());
  weights_.resize(rest_.vertices.size());
  Master g;
  g.name = "ground";
  g.kind = MasterKind::Fixed;
  addMaster(std::move(g));
  for (std::size_t v = 0; v < rest_.vertices.size(); ++v) setInfluences(static_cast<int>(v), {{0, 1.0}});
}

int SkinMesh::addMaster(Master m) {
  if (m.name.empty() || m.name.find_first_of(",\"\r\n") != std::string::npos || core::trim(m.name) != m.name)
    throw InputError("skinning: master name '" + m.name + "' must be non-empty without commas, quotes or surrounding blanks");
  if (findMaster(m.name) >= 0) throw InputError("skinning: a master named '" + m.name + "' exists already");
  masters_.push_back(std::move(m));
  return static_cast<int>(masters_.size()) - 1;
}

int SkinMesh::addFeMaster(const std::string& name, core::VolumeMesh restMesh, FeRotation rotation) {
  if (restMesh.cells.empty()) throw InputError("skinning: FE master '" + name + "' has no elements");
  Master m;
  m.name = name;
  m.kind = MasterKind::Fe;
  m.nodes = restMesh.nodes;
  m.fe = std::make_shared<const FeEmbedding>(std::move(restMesh), rotation);
  m.hasGeometry = true;
  return addMaster(std::move(m));
}

int SkinMesh::addFrameMaster(const std::string& name, const Eigen::Isometry3d& restPose, const core::TriMesh& restSurface) {
  Master m;
  m.name = name;
  m.kind = MasterKind::Frame;
  m.rest = m.pose = restPose;
  m.origin = restPose.translation();
  if (!restSurface.faces.empty()) {
    m.tree = std::make_shared<const core::TriangleTree>(restSurface);
    m.hasGeometry = true;
  }
  return addMaster(std::move(m));
}

int SkinMesh::addFixedMaster(const std::string& name, const core::TriMesh& restSurface) {
  Master m;
  m.name = name;
  m.kind = MasterKind::Fixed;
  if (!restSurface.faces.empty()) {
    m.tree = std::make_shared<const core::TriangleTree>(restSurface);
    m.hasGeometry = true;
  }
  return addMaster(std::move(m));
}

int SkinMesh::findMaster(const std::string& name) const {
  for (std::size_t i = 0; i < masters_.size(); ++i)
    if (masters_[i].name == name) return static_cast<int>(i);
  return -1;
}

int SkinMesh::master(const std::string& name) const {
  const int m = findMaster(name);
  if (m < 0) {
    std::string known;
    for (const Master& k : masters_) known += (known.empty() ? "" : ", ") + k.name;
    throw InputError("skinning: no master named '" + name + "' (masters: " + known + ")");
  }
  return m;
}

// ------------------------------------------------------------------ weights

std::vector<double> SkinMesh::masterDistances(const Vec3& X) const { return distances(X, nullptr); }

std::vector<double> SkinMesh::distances(const Vec3& X, Attachments* att, std::vector<Vec3>* nearest) const {
  std::vector<double> d(masters_.size(), kInf);
  if (att) att->assign(masters_.size(), nullptr);
  if (nearest) nearest->assign(masters_.size(), X);
  Vec3* q = nullptr;
  for (std::size_t k = 0; k < masters_.size(); ++k) {
    const Master& m = masters_[k];
    if (m.kind == MasterKind::Fe) {
      q = nearest ? &(*nearest)[k] : nullptr;
      auto a = std::make_shared<const FeAttachment>(m.fe->attach(X));
      d[k] = a->inside ? 0.0 : m.fe->restDistance(X, false, q);
      if (att) (*att)[k] = a;
    } else if (m.hasGeometry)
      d[k] = m.tree->distance(X);
    else if (m.kind == MasterKind::Frame)
      d[k] = (X - m.origin).norm();
  }
  return d;
}

void SkinMesh::computeWeights(const WeightOptions& o) {
  if (!(o.normalBias >= 0) || !(o.power > 0) || !(o.sigma > 0) || !(o.distanceFloor > 0) || !(o.cutoff >= 0) || o.nearest < 0 || !(o.minWeight >= 0) ||
      !(o.minWeight < 1))
    throw InputError("skinning: weight options need power > 0, sigma > 0, distanceFloor > 0, cutoff >= 0, nearest >= 0, 0 <= minWeight < 1");
  // Outward vertex normals (area-weighted), for the normal bias.
  std::vector<Vec3> normal(rest_.vertices.size(), Vec3::Zero());
  if (o.normalBias > 0) {
    for (const auto& f : rest_.faces) {
      const Vec3 a = (rest_.vertices[f[1]] - rest_.vertices[f[0]]).cross(rest_.vertices[f[2]] - rest_.vertices[f[0]]);
      for (int k = 0; k < 3; ++k) normal[f[k]] += a;
    }
    double vol = 0;
    for (const auto& f : rest_.faces) vol += rest_.vertices[f[0]].dot(rest_.vertices[f[1]].cross(rest_.vertices[f[2]]));
    for (Vec3& n : normal) n = (vol < 0 ? -1.0 : 1.0) * n.normalized();
  }
  for (std::size_t v = 0; v < rest_.vertices.size(); ++v) {
    Attachments att;
    std::vector<Vec3> nearest;
    const Vec3& X = rest_.vertices[v];
    const std::vector<double> d = distances(X, &att, &nearest);
    std::vector<std::pair<double, int>> cand;
    for (std::size_t k = 0; k < d.size(); ++k) {
      if (!std::isfinite(d[k])) continue;
      double dk = std::max(d[k], o.distanceFloor);
      if (o.normalBias > 0 && normal[v].allFinite() && d[k] > o.distanceFloor) {
        const double c = (nearest[k] - X).normalized().dot(normal[v]);
        dk *= 1 + o.normalBias * (1 - c) / 2;
      }
      cand.emplace_back(dk, static_cast<int>(k));
    }
    if (cand.empty()) {
      setInfluences(static_cast<int>(v), {{0, 1.0}});  // nothing to follow: ground
      continue;
    }
    std::sort(cand.begin(), cand.end());
    const double dmin = cand.front().first;
    std::vector<VertexWeight> w;
    for (const auto& [dk, k] : cand) {
      if (dk > dmin + o.cutoff) break;
      if (o.nearest > 0 && static_cast<int>(w.size()) >= o.nearest) break;
      const double wk = o.function == WeightFunction::InverseDistance ? std::pow(dmin / dk, o.power)
                                                                       : std::exp(-(dk * dk - dmin * dmin) / (2 * o.sigma * o.sigma));
      w.push_back({k, wk});
    }
    double sum = 0;
    for (const VertexWeight& x : w) sum += x.weight;
    std::vector<VertexWeight> kept;
    for (const VertexWeight& x : w)
      if (x.weight >= o.minWeight * sum) kept.push_back(x);
    setInfluences(static_cast<int>(v), std::move(kept), &att);
  }
}

void SkinMesh::setVertexWeights(int vertex, const std::vector<VertexWeight>& weights) {
  if (vertex < 0 || vertex >= static_cast<int>(rest_.vertices.size()))
    throw InputError("skinning: vertex " + std::to_string(vertex) + " is not in the skin (" + std::to_string(rest_.vertices.size()) +
                     " vertices)");
  std::vector<VertexWeight> w;
  for (const VertexWeight& x : weights) {
    if (x.master < 0 || x.master >= numMasters())
      throw InputError("skinning: vertex " + std::to_string(vertex) + ": no master " + std::to_string(x.master));
    if (!std::isfinite(x.weight) || x.weight < 0)
      throw InputError("skinning: vertex " + std::to_string(vertex) + ": weight " + core::describeNumber(x.weight) + " for master '" +
                       masters_[x.master].name + "' must be finite and >= 0");
    if (x.weight > 0) w.push_back(x);
  }
  setInfluences(vertex, std::move(w));
}

void SkinMesh::setInfluences(int vertex, std::vector<VertexWeight> w, const Attachments* att) {
  // Merge duplicates, normalise, attach to FE masters.
  std::map<int, double> merged;
  for (const VertexWeight& x : w) merged[x.master] += x.weight;
  double sum = 0;
  for (const auto& [m, x] : merged) sum += x;
  if (!(sum > 0)) throw InputError("skinning: vertex " + std::to_string(vertex) + " has no positive weight");
  std::vector<VertexWeight> norm;
  std::vector<Influence> inf;
  for (const auto& [m, x] : merged) {
    norm.push_back({m, x / sum});
    Influence i{m, x / sum, nullptr};
    if (masters_[m].kind == MasterKind::Fe) {
      // The attachment given, or this vertex's existing one to the same master, or a new one.
      if (att && static_cast<int>(att->size()) > m) i.attachment = (*att)[m];
      for (const Influence& old : influences_[vertex])
        if (!i.attachment && old.master == m) i.attachment = old.attachment;
      if (!i.attachment) i.attachment = std::make_shared<const FeAttachment>(masters_[m].fe->attach(rest_.vertices[vertex]));
    }
    inf.push_back(i);
  }
  weights_[vertex] = std::move(norm);
  influences_[vertex] = std::move(inf);
}

const std::vector<VertexWeight>& SkinMesh::vertexWeights(int vertex) const { return weights_.at(vertex); }

int SkinMesh::applyWeightOverrides(const std::string& text, const std::string& name) {
  core::LineReader r(text, name);
  std::string_view line;
  bool header = false;
  std::map<int, std::vector<VertexWeight>> rows;
  std::map<int, long> firstLine;
  while (r.next(line)) {
    const std::string_view t = core::trim(line);
    if (t.empty() || t.front() == '#') continue;
    std::vector<std::string_view> f;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= t.size(); ++i)
      if (i == t.size() || t[i] == ',') {
        f.push_back(core::trim(t.substr(start, i - start)));
        start = i + 1;
      }
    if (f.size() != 3) throw r.error("expected 3 comma-separated fields (vertex,master,weight), found " + std::to_string(f.size()));
    if (!header) {
      if (core::lowerAscii(f[0]) != "vertex" || core::lowerAscii(f[1]) != "master" || core::lowerAscii(f[2]) != "weight")
        throw r.error("expected the header 'vertex,master,weight'");
      header = true;
      continue;
    }
    long long v;
    if (!core::parseInteger(f[0], v) || v < 0 || v >= static_cast<long long>(rest_.vertices.size()))
      throw r.error("vertex '" + std::string(f[0]) + "' is not a vertex index in [0, " + std::to_string(rest_.vertices.size()) + ")");
    const int m = findMaster(std::string(f[1]));
    if (m < 0) {
      std::string known;
      for (const Master& k : masters_) known += (known.empty() ? "" : ", ") + k.name;
      throw r.error("no master named '" + std::string(f[1]) + "' (masters: " + known + ")");
    }
    double w;
    if (!core::parseFiniteDouble(f[2], w) || w < 0) throw r.error("weight '" + std::string(f[2]) + "' must be a finite number >= 0");
    for (const VertexWeight& x : rows[static_cast<int>(v)])
      if (x.master == m) throw r.error("vertex " + std::to_string(v) + " lists master '" + std::string(f[1]) + "' twice");
    rows[static_cast<int>(v)].push_back({m, w});
    firstLine.emplace(static_cast<int>(v), r.lineNumber());
  }
  if (!header) throw InputError(name + ": no header 'vertex,master,weight'");
  for (const auto& [v, w] : rows) {
    double sum = 0;
    for (const VertexWeight& x : w) sum += x.weight;
    if (!(sum > 0)) throw r.errorAt(firstLine[v], "vertex " + std::to_string(v) + ": its weights are all zero");
  }
  for (const auto& [v, w] : rows) setVertexWeights(v, w);
  return static_cast<int>(rows.size());
}

int SkinMesh::applyWeightOverridesFile(const std::string& path) { return applyWeightOverrides(core::readFileBytes(path), path); }

std::string SkinMesh::formatWeights() const {
  std::string out = "# orosim skin weights (normalised per vertex); vertex 0-based\nvertex,master,weight\n";
  for (std::size_t v = 0; v < weights_.size(); ++v)
    for (const VertexWeight& x : weights_[v]) {
      out += std::to_string(v) + "," + masters_[x.master].name + ",";
      core::appendDouble(out, x.weight);
      out += "\n";
    }
  return out;
}

// ------------------------------------------------------------------ state

void SkinMesh::setFeNodes(int m, const std::vector<Vec3>& x) {
  Master& M = masters_.at(m);
  if (M.kind != MasterKind::Fe) throw InputError("skinning: master '" + M.name + "' is not an FE master");
  if (x.size() != M.fe->numNodes())
    throw InputError("skinning: FE master '" + M.name + "' has " + std::to_string(M.fe->numNodes()) + " nodes, given " +
                     std::to_string(x.size()));
  M.nodes = x;
}

void SkinMesh::setFeNodes(int m, const Eigen::VectorXd& x) {
  std::vector<Vec3> v(x.size() / 3);
  if (x.size() % 3 != 0) throw InputError("skinning: an FE position vector needs 3 entries a node");
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = x.segment<3>(3 * i);
  setFeNodes(m, v);
}

void SkinMesh::setFramePose(int m, const Eigen::Isometry3d& pose) {
  Master& M = masters_.at(m);
  if (M.kind != MasterKind::Frame) throw InputError("skinning: master '" + M.name + "' is not a frame master");
  M.pose = pose;
}

const std::vector<Vec3>& SkinMesh::feNodes(int m) const { return masters_.at(m).nodes; }
const Eigen::Isometry3d& SkinMesh::framePose(int m) const { return masters_.at(m).pose; }
const Eigen::Isometry3d& SkinMesh::frameRestPose(int m) const { return masters_.at(m).rest; }

void SkinMesh::resetToRest() {
  for (Master& m : masters_) {
    if (m.kind == MasterKind::Fe) m.nodes = m.fe->restMesh().nodes;
    m.pose = m.rest;
  }
  current_ = rest_;
}

namespace {

// The DQ blend of a vertex's frame influences (sign-aligned with the heaviest frame).
struct FrameBlend {
  DualQuat b;
  double total = 0;
  std::vector<std::pair<int, double>> signedWeights;  // (influence index, sigma_k w_k)
};

}  // namespace

Vec3 SkinMesh::vertexPosition(int v) const {
  const Vec3& p0 = rest_.vertices[v];
  Vec3 p = Vec3::Zero();
  DualQuat b;
  double wf = 0;
  Quat pivot;
  double pivotWeight = -1;
  if (blending_ == FrameBlending::DualQuaternion)
    for (const Influence& i : influences_[v])
      if (masters_[i.master].kind == MasterKind::Frame && i.weight > pivotWeight) {
        pivotWeight = i.weight;
        pivot = Quat::fromRotation(relative(masters_[i.master]).linear());
      }
  for (const Influence& i : influences_[v]) {
    const Master& m = masters_[i.master];
    switch (m.kind) {
      case MasterKind::Fixed: p += i.weight * p0; break;
      case MasterKind::Fe: p += i.weight * m.fe->position(*i.attachment, m.nodes); break;
      case MasterKind::Frame: {
        const Eigen::Isometry3d M = relative(m);
        if (blending_ == FrameBlending::Linear) {
          p += i.weight * (M * p0);
        } else {
          const DualQuat q = DualQuat::fromIsometry(M);
          b = b + q * (i.weight * (q.real.dot(pivot) < 0 ? -1.0 : 1.0));
          wf += i.weight;
        }
        break;
      }
    }
  }
  if (wf > 0) p += wf * dualQuatTransform(b, p0);
  return p;
}

void SkinMesh::update() {
  current_.faces = rest_.faces;
  current_.vertices.resize(rest_.vertices.size());
  for (std::size_t v = 0; v < rest_.vertices.size(); ++v) current_.vertices[v] = vertexPosition(static_cast<int>(v));
}

// ------------------------------------------------------------------ two-way coupling

std::vector<MasterLoad> SkinMesh::masterLoads(const std::vector<Vec3>& f, bool rotationTerm) const {
  if (f.size() != rest_.vertices.size())
    throw InputError("skinning: " + std::to_string(f.size()) + " vertex forces for " + std::to_string(rest_.vertices.size()) + " vertices");
  std::vector<MasterLoad> out(masters_.size());
  for (std::size_t k = 0; k < masters_.size(); ++k)
    if (masters_[k].kind == MasterKind::Fe) out[k].nodeForces.assign(masters_[k].fe->numNodes(), Vec3::Zero());
  for (std::size_t v = 0; v < rest_.vertices.size(); ++v) {
    const Vec3& p0 = rest_.vertices[v];
    const Vec3& fv = f[v];
    // DQ blend of this vertex's frames, for the frame Jacobians below.
    DualQuat b;
    double wf = 0;
    Quat pivot;
    double pivotWeight = -1;
    for (const Influence& i : influences_[v])
      if (masters_[i.master].kind == MasterKind::Frame && i.weight > pivotWeight) {
        pivotWeight = i.weight;
        pivot = Quat::fromRotation(relative(masters_[i.master]).linear());
      }
    if (blending_ == FrameBlending::DualQuaternion)
      for (const Influence& i : influences_[v])
        if (masters_[i.master].kind == MasterKind::Frame) {
          const DualQuat q = DualQuat::fromIsometry(relative(masters_[i.master]));
          b = b + q * (i.weight * (q.real.dot(pivot) < 0 ? -1.0 : 1.0));
          wf += i.weight;
        }
    for (const Influence& i : influences_[v]) {
      const Master& m = masters_[i.master];
      MasterLoad& L = out[i.master];
      switch (m.kind) {
        case MasterKind::Fixed:
          L.force += i.weight * fv;
          L.moment += p0.cross(i.weight * fv);
          break;
        case MasterKind::Fe: m.fe->addNodeForces(*i.attachment, m.nodes, fv, i.weight, rotationTerm, L.nodeForces); break;
        case MasterKind::Frame: {
          const Eigen::Isometry3d M = relative(m);
          const Vec3 o = m.pose.translation();
          if (blending_ == FrameBlending::Linear) {
            // delta p = w (delta o + delta theta x (M p0 - o)).
            L.force += i.weight * fv;
            L.moment += (M * p0 - o).cross(i.weight * fv);
          } else {
            // delta p = wf d(DQB)/d(b) . s_k w_k delta q_k for the frame's twist (dtheta, do):
            // delta r = 1/2 dtheta r, delta t = do + dtheta x (t - o), delta d = 1/2 (dt r + t dr).
            const DualQuat q = DualQuat::fromIsometry(M);
            const double sw = i.weight * (q.real.dot(pivot) < 0 ? -1.0 : 1.0);
            const Vec3 t = M.translation();
            for (int axis = 0; axis < 6; ++axis) {
              Vec3 dth = Vec3::Zero(), dorg = Vec3::Zero();
              (axis < 3 ? dth : dorg)[axis % 3] = 1;
              DualQuat dq;
              dq.real = Quat::pure(dth) * q.real * 0.5;
              const Vec3 dt = dorg + dth.cross(t - o);
              dq.dual = (Quat::pure(dt) * q.real + Quat::pure(t) * dq.real) * 0.5;
              const double g = fv.dot(wf * dualQuatTransformVariation(b, dq * sw, p0));
              (axis < 3 ? L.moment : L.force)[axis % 3] += g;
            }
          }
          break;
        }
      }
    }
  }
  return out;
}

std::vector<Vec3> pressureForces(const core::TriMesh& s, double pressure) {
  std::vector<Vec3> f(s.vertices.size(), Vec3::Zero());
  for (const auto& t : s.faces) {
    const Vec3 a = 0.5 * (s.vertices[t[1]] - s.vertices[t[0]]).cross(s.vertices[t[2]] - s.vertices[t[0]]);
    for (int k = 0; k < 3; ++k) f[t[k]] += pressure * a / 3.0;
  }
  return f;
}

}  // namespace orosim::airway
