// Tongue-palate contact as a penalty inside the implicit step: every surface node of the FE
// body that lies on the wrong side of the oriented palate surface (whose face normals point
// to the side the tongue may occupy) is pushed back along the face normal with a force
// k * depth, and the stiffness k n n' enters the Newton tangent. Closest points come from a
// CGAL AABB tree over the palate triangles (kept in contact.cpp only).
#pragma once
#include <memory>
#include <vector>

#include "fem/force_term.h"
#include "src/core/mesh.h"

namespace orosim::model {

struct ContactReport {
  int activeNodes = 0;
  double maxPenetration = 0;  // m, over all surface nodes (also when the contact is off)
  double totalForce = 0;      // N, magnitude of the summed contact force
};

class PalateContact : public fem::ForceTerm {
 public:
  // `stiffness` in N/m per node; 0 picks 1e4 N/m (about 1000 x the tissue's nodal stiffness
  // of the template tongue, so a 1 N push penetrates ~0.1 mm / number of contact nodes).
  PalateContact(const fem::FeModel& body, const core::TriMesh& palate, double stiffness = 0);
  ~PalateContact() override;

  double add(const fem::Vector& x, fem::Vector& f, fem::SparseMatrix* K) override;
  // Penetration of the surface nodes at x (independent of whether the term is in a solver).
  ContactReport measure(const fem::Vector& x) const;
  const ContactReport& lastReport() const { return last_; }
  double stiffness() const { return k_; }
  const std::vector<int>& surfaceNodes() const { return nodes_; }
  // Depth beyond which a node behind the surface is not considered in contact (a node far
  // above an open palate sheet is not "inside" it), m.
  void setMaxDepth(double d) { maxDepth_ = d; }
  // Width of the fade beyond the sheet's rim, m.
  void setRimFade(double b) { rimFade_ = b; }

  // The penalty at one node position p behind the sheet: E = k dist^2 / 2 (dist to the
  // closest sheet point; the side from the pseudo-normal of the face, edge or vertex it lies
  // on), and beside the sheet's rim E = k delta^2 w(l) / 2, delta behind the rim face's
  // plane, l beyond the rim, w = 1 - 3 s^2 + 2 s^3 with s = l / rimFade, so that the force is
  // continuous where
  // a node passes under the rim (a node switching between "behind" and "beside" otherwise
  // takes or drops k x depth at once: a Newton limit cycle). push = -grad E, K = Hess E.
  struct Penalty {
    double depth = 0, energy = 0;  // depth: dist, or beside the rim delta sqrt(w) (the same energy)
    fem::Vec3 push = fem::Vec3::Zero();
    fem::Mat3 K = fem::Mat3::Zero();
  };
  bool penalty(const fem::Vec3& p, Penalty& out) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
  std::vector<int> nodes_;
  std::vector<std::vector<int>> diag_;  // per surface node: value indices of its 3x3 block in K
  double k_;
  double maxDepth_ = 5e-3;
  double rimFade_ = 1e-3;
  ContactReport last_;
};

}  // namespace orosim::model
