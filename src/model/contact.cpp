#include "src/model/contact.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <array>
#include <map>

#include "src/core/error.h"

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
  std::vector<std::vector<std::pair<fem::Vec3, fem::Vec3>>> rims;  // per face: its edges on the sheet's boundary
  ::orosim::model::Tree tree;
};

PalateContact::PalateContact(const fem::FeModel& body, const core::TriMesh& palate, double stiffness)
    : tree_(std::make_unique<Tree>()), k_(stiffness > 0 ? stiffness : 1e4) {
  if (palate.faces.empty()) throw InputError("contact: the palate surface has no faces");
  std::map<std::pair<int, int>, int> edgeUse;
  for (const auto& f : palate.faces)
    for (int k = 0; k < 3; ++k) ++edgeUse[std::minmax(f[k], f[(k + 1) % 3])];
  for (const auto& f : palate.faces) {
    const fem::Vec3 &a = palate.vertices[f[0]], &b = palate.vertices[f[1]], &c = palate.vertices[f[2]];
    const fem::Vec3 n = (b - a).cross(c - a);
    if (!(n.norm() > 0)) continue;  // degenerate face: no normal, no contact
    tree_->triangles.emplace_back(Point(a[0], a[1], a[2]), Point(b[0], b[1], b[2]), Point(c[0], c[1], c[2]));
    tree_->normals.push_back(n.normalized());
    std::vector<std::pair<fem::Vec3, fem::Vec3>> rim;
    for (int k = 0; k < 3; ++k)
      if (edgeUse[std::minmax(f[k], f[(k + 1) % 3])] == 1) rim.emplace_back(palate.vertices[f[k]], palate.vertices[f[(k + 1) % 3]]);
    tree_->rims.push_back(rim);
  }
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

bool PalateContact::gap(const fem::Vec3& p, double* g, fem::Vec3* n) const {
  const auto hit = tree_->tree.closest_point_and_primitive(Point(p[0], p[1], p[2]));
  const fem::Vec3 c(hit.first.x(), hit.first.y(), hit.first.z());
  const std::size_t face = static_cast<std::size_t>(hit.second - tree_->triangles.cbegin());
  const fem::Vec3 d = p - c;
  const double dist = d.norm();
  // Behind the sheet when on the back side of the closest face...
  if (!(d.dot(tree_->normals[face]) < 0) || dist > maxDepth_) return false;
  // ...and not beside it: a closest point on the sheet's rim means the node is outside.
  for (const auto& [a, b] : tree_->rims[face]) {
    const fem::Vec3 e = b - a;
    const double t = std::clamp((c - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    if ((a + t * e - c).norm() <= 1e-12 + 1e-9 * e.norm()) return false;
  }
  // Push along the distance gradient (continuous across faces, unlike the face normals).
  *g = -dist;
  *n = dist > 0 ? fem::Vec3(-d / dist) : tree_->normals[face];
  return true;
}

ContactReport PalateContact::measure(const fem::Vector& x) const {
  ContactReport r;
  for (int node : nodes_) {
    double g;
    fem::Vec3 n;
    if (gap(x.segment<3>(3 * node), &g, &n)) {
      ++r.activeNodes;
      r.maxPenetration = std::max(r.maxPenetration, -g);
    }
  }
  return r;
}

double PalateContact::add(const fem::Vector& x, fem::Vector& f, fem::SparseMatrix* K) {
  ContactReport r;
  fem::Vec3 total = fem::Vec3::Zero();
  double energy = 0;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const int node = nodes_[i];
    double g;
    fem::Vec3 n;
    if (!gap(x.segment<3>(3 * node), &g, &n)) continue;
    // Push force k (-g) n: enters the internal force with the opposite sign.
    const fem::Vec3 push = k_ * (-g) * n;
    f.segment<3>(3 * node) -= push;
    total += push;
    energy += 0.5 * k_ * g * g;
    ++r.activeNodes;
    r.maxPenetration = std::max(r.maxPenetration, -g);
    if (K) {
      double* v = K->valuePtr();
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          if (diag_[i][3 * a + b] >= 0) v[diag_[i][3 * a + b]] += k_ * n[a] * n[b];
    }
  }
  r.totalForce = total.norm();
  last_ = r;
  return energy;
}

}  // namespace orosim::model
