#include "src/model/contact.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <array>
#include <map>

#include "src/core/error.h"
#include "src/core/log.h"

namespace orosim::model {

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
}  // namespace

struct PalateContact::Tree {
  std::vector<Triangle> triangles;
  std::vector<fem::Vec3> normals;
  std::vector<std::array<int, 3>> faces;  // vertex ids of each kept face
  std::vector<fem::Vec3> vertices;
  // Pseudo-normals (Baerentzen and Aanaes): per edge the sum of its faces' normals, per
  // vertex the angle-weighted sum; the side of a point whose closest point is on an edge or
  // a vertex is the sign of its offset along these (consistent whichever face the tree
  // returns), where the face normal of an arbitrary neighbour can flip it.
  struct Edge {
    int faces = 0;                            // 1 on the sheet's rim
    fem::Vec3 normal = fem::Vec3::Zero();     // the pseudo-normal
  };
  std::map<std::pair<int, int>, Edge> edges;
  std::vector<fem::Vec3> vertexNormals;
  std::vector<bool> onRim;                     // per vertex
  ::orosim::model::Tree tree;
};

PalateContact::PalateContact(const fem::FeModel& body, const core::TriMesh& palate, double stiffness)
    : tree_(std::make_unique<Tree>()), k_(stiffness > 0 ? stiffness : 1e4) {
  if (palate.faces.empty()) throw InputError("contact: the palate surface has no faces");
  Tree& T = *tree_;
  T.vertices = palate.vertices;
  T.vertexNormals.assign(palate.vertices.size(), fem::Vec3::Zero());
  T.onRim.assign(palate.vertices.size(), false);
  for (const auto& f : palate.faces) {
    const fem::Vec3 &a = palate.vertices[f[0]], &b = palate.vertices[f[1]], &c = palate.vertices[f[2]];
    const fem::Vec3 n = (b - a).cross(c - a);
    if (!(n.norm() > 0)) continue;  // degenerate face: no normal, no contact
    const fem::Vec3 u = n.normalized();
    T.triangles.emplace_back(Point(a[0], a[1], a[2]), Point(b[0], b[1], b[2]), Point(c[0], c[1], c[2]));
    T.normals.push_back(u);
    T.faces.push_back({f[0], f[1], f[2]});
    for (int k = 0; k < 3; ++k) {
      const auto e = std::minmax(f[k], f[(k + 1) % 3]);
      Tree::Edge& edge = T.edges[e];
      ++edge.faces;
      edge.normal += u;
      const fem::Vec3 &p = palate.vertices[f[k]], &q = palate.vertices[f[(k + 1) % 3]], &r = palate.vertices[f[(k + 2) % 3]];
      const double angle = std::acos(std::clamp((q - p).normalized().dot((r - p).normalized()), -1.0, 1.0));
      T.vertexNormals[f[k]] += angle * u;
    }
  }
  if (T.faces.empty()) throw InputError("contact: every face of the palate surface is degenerate");
  for (const auto& [e, edge] : T.edges)
    if (edge.faces == 1) T.onRim[e.first] = T.onRim[e.second] = true;
  tree_->tree.insert(tree_->triangles.cbegin(), tree_->triangles.cend());
  tree_->tree.accelerate_distance_queries();
  // Surface nodes of the body: the vertices of its boundary surface, matched back to node
  // ids by their (exactly copied) coordinates.
  const core::TriMesh surf = body.mesh().boundarySurface();
  std::map<std::array<double, 3>, int> id;
  for (int n = 0; n < body.numNodes(); ++n) {
    const fem::Vec3& X = body.mesh().nodes[n];
    id.emplace(std::array<double, 3>{X[0], X[1], X[2]}, n);
  }
  for (const fem::Vec3& v : surf.vertices) {
    auto it = id.find({v[0], v[1], v[2]});
    if (it == id.end()) throw InputError("contact: a boundary vertex is not a node of the FE body");
    nodes_.push_back(it->second);
  }
  std::sort(nodes_.begin(), nodes_.end());
  nodes_.erase(std::unique(nodes_.begin(), nodes_.end()), nodes_.end());
  // Value indices of each surface node's diagonal 3x3 block in the pattern.
  const fem::SparseMatrix& P = body.pattern();
  for (int n : nodes_) {
    std::vector<int> idx(9, -1);
    for (int c = 0; c < 3; ++c) {
      const int col = 3 * n + c;
      for (int k = P.outerIndexPtr()[col]; k < P.outerIndexPtr()[col + 1]; ++k) {
        const int r = P.innerIndexPtr()[k] - 3 * n;
        if (r >= 0 && r < 3) idx[3 * r + c] = k;
      }
    }
    diag_.push_back(idx);
  }
}

PalateContact::~PalateContact() = default;

bool PalateContact::penalty(const fem::Vec3& p, Penalty& out) const {
  const Tree& T = *tree_;
  const auto hit = T.tree.closest_point_and_primitive(Point(p[0], p[1], p[2]));
  const fem::Vec3 c(hit.first.x(), hit.first.y(), hit.first.z());
  const std::size_t face = static_cast<std::size_t>(hit.second - T.triangles.cbegin());
  const fem::Vec3 d = p - c;
  const double dist = d.norm();
  if (dist > maxDepth_) return false;
  // Where on the face the closest point lies: barycentric coordinates, a coordinate within
  // a relative 1e-9 of 0 putting it on the opposite edge (two: on a vertex).
  const auto& F = T.faces[face];
  const fem::Vec3 &a = T.vertices[F[0]], &b = T.vertices[F[1]], &cc = T.vertices[F[2]];
  const fem::Vec3 nf = (b - a).cross(cc - a);
  const double area2 = nf.squaredNorm();
  const double l0 = (b - c).cross(cc - c).dot(nf) / area2, l1 = (cc - c).cross(a - c).dot(nf) / area2;
  const double lam[3] = {l0, l1, 1 - l0 - l1};
  int zero = 0, free = -1, k0 = -1;
  for (int k = 0; k < 3; ++k)
    if (lam[k] <= 1e-9) ++zero, k0 = k;
    else free = k;
  const fem::Vec3& N = T.normals[face];
  bool rim = false;
  fem::Vec3 side = N;
  fem::Mat3 H = N * N.transpose();  // Hessian of dist^2 / 2: N N' with the closest point inside a face
  if (zero == 1) {  // on the edge opposite vertex k0
    const auto e = std::minmax(F[(k0 + 1) % 3], F[(k0 + 2) % 3]);
    const Tree::Edge& edge = T.edges.at(e);
    rim = edge.faces == 1;
    side = edge.normal;
    const fem::Vec3 t = (T.vertices[e.second] - T.vertices[e.first]).normalized();
    H = fem::Mat3::Identity() - t * t.transpose();  // the closest point slides along the edge
  } else if (zero >= 2) {  // on vertex `free`
    rim = T.onRim[F[free]];
    side = T.vertexNormals[F[free]];
    H = fem::Mat3::Identity();  // the closest point stays on the vertex
  }
  if (!rim) {
    if (!(d.dot(side) < 0)) return false;  // in front of the sheet
    // E = k dist^2 / 2: the push along the distance gradient (continuous across faces).
    out.depth = dist;
    out.energy = 0.5 * k_ * dist * dist;
    out.push = -k_ * d;
    out.K = k_ * H;
    return true;
  }
  // Beside the rim of the open sheet: behind the rim face's plane by delta and beyond the rim
  // by l in that plane. E = k delta^2 w(l) / 2 with w = 1 - 3 s^2 + 2 s^3 (s = l / b) fading
  // over b: w(0) = 1 and w'(0) = 0, so that energy and force are continuous where the
  // closest point leaves the face for its rim (there the face's own k delta N), and both
  // vanish smoothly at l = b. Its exact gradient and
  // Hessian: delta' = -N, l' = m (m the in-plane unit direction away from the rim; for a
  // rim vertex m turns with p: l'' = (I - N N' - m m') / l).
  const double delta = -d.dot(N);
  if (!(delta > 0)) return false;
  const fem::Vec3 L = d + delta * N;
  const double l = L.norm(), bw = rimFade_;
  if (l >= bw) return false;
  const fem::Vec3 m = l > 0 ? fem::Vec3(L / l) : fem::Vec3::Zero();
  const double sl = l / bw, w = 1 - sl * sl * (3 - 2 * sl), w1 = 6 * sl * (sl - 1) / bw, w2 = (12 * sl - 6) / (bw * bw);
  out.depth = delta * std::sqrt(w);  // the penetration with the same energy, k depth^2 / 2
  out.energy = 0.5 * k_ * delta * delta * w;
  // grad E = k (delta w (-N) + delta^2 w' m / 2); the push is -grad E.
  out.push = k_ * (delta * w * N - 0.5 * delta * delta * w1 * m);
  fem::Mat3 K = w * N * N.transpose() - delta * w1 * (N * m.transpose() + m * N.transpose()) +
                0.5 * delta * delta * w2 * m * m.transpose();
  if (zero >= 2 && l > 0)
    K += 0.5 * delta * delta * w1 * (fem::Mat3::Identity() - N * N.transpose() - m * m.transpose()) / l;
  out.K = k_ * K;
  return true;
}

ContactReport PalateContact::measure(const fem::Vector& x) const {
  ContactReport r;
  Penalty pe;
  for (int node : nodes_)
    if (penalty(x.segment<3>(3 * node), pe)) {
      ++r.activeNodes;
      r.maxPenetration = std::max(r.maxPenetration, pe.depth);
    }
  return r;
}

double PalateContact::add(const fem::Vector& x, fem::Vector& f, fem::SparseMatrix* K) {
  ContactReport r;
  fem::Vec3 total = fem::Vec3::Zero();
  double energy = 0;
  Penalty pe;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const int node = nodes_[i];
    if (!penalty(x.segment<3>(3 * node), pe)) continue;
    // The push enters the internal force with the opposite sign.
    f.segment<3>(3 * node) -= pe.push;
    total += pe.push;
    energy += pe.energy;
    ++r.activeNodes;
    r.maxPenetration = std::max(r.maxPenetration, pe.depth);
    if (K) {
      double* v = K->valuePtr();
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          if (diag_[i][3 * a + b] >= 0) v[diag_[i][3 * a + b]] += pe.K(a, b);
    }
  }
  r.totalForce = total.norm();
  if (core::logEnabled(core::LogLevel::Debug))
    core::logDebug() << "contact: " << r.activeNodes << " nodes, max penetration " << r.maxPenetration << " m, force " << r.totalForce << " N";
  last_ = r;
  return energy;
}

}  // namespace orosim::model
