#include "src/model/contact.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <list>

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
  ::orosim::model::Tree tree;
};

PalateContact::PalateContact(const fem::FeModel& body, const core::TriMesh& palate, double stiffness)
    : tree_(std::make_unique<Tree>()), k_(stiffness > 0 ? stiffness : 1e4) {
  if (palate.faces.empty()) throw InputError("contact: the palate surface has no faces");
  for (const auto& f : palate.faces) {
    const fem::Vec3 &a = palate.vertices[f[0]], &b = palate.vertices[f[1]], &c = palate.vertices[f[2]];
    const fem::Vec3 n = (b - a).cross(c - a);
    if (!(n.norm() > 0)) continue;  // degenerate face: no normal, no contact
    tree_->triangles.emplace_back(Point(a[0], a[1], a[2]), Point(b[0], b[1], b[2]), Point(c[0], c[1], c[2]));
    tree_->normals.push_back(n.normalized());
  }
  tree_->tree.insert(tree_->triangles.cbegin(), tree_->triangles.cend());
  tree_->tree.accelerate_distance_queries();
  // Surface nodes of the body: boundarySurface() keeps the used nodes in their original order.
  const core::TriMesh surf = body.mesh().boundarySurface();
  std::size_t j = 0;
  for (int n = 0; n < body.numNodes() && j < surf.vertices.size(); ++n)
    if (body.mesh().nodes[n] == surf.vertices[j]) {
      nodes_.push_back(n);
      ++j;
    }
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
  *n = tree_->normals[face];
  *g = (p - c).dot(*n);
  // Behind the sheet only when the closest point lies (nearly) straight along the normal:
  // a node beside the sheet's rim is not inside it.
  const double lateral = ((p - c) - *g * *n).norm();
  return *g < 0 && -*g <= maxDepth_ && lateral <= 0.5 * std::abs(*g) + 1e-9;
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
