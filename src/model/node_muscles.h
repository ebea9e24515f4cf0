// Point-to-point muscles with one end on an FE node or embedded in an element (the other on
// a body or ground, via points on bodies): the FE side of the coupled step. The muscle itself is an ordinary
// Simbody force (muscles/point_muscle.h) whose node end is an ExternalPoint kept here at the
// node's trial position and velocity; it pulls the body end towards the node. This term
// pulls the node towards the path's next point with the same tension T(l, ldot, a), and
// gives the solver both derivatives of that pull: with respect to the node (the tangent,
// into K) and with respect to the bodies' unknowns z (ForceTerm::couplingDerivative), so the
// monolithic Newton step sees the muscle as one spring between the two subsystems:
//
//   -d g/d x_node = (T_l + T_v c) u u' + T / l_1 (I - u u')
//   -d g/d z      = -(u (T_l + T_v c) dl/dz + T / l_1 (I - u u') J_1)
//
// (an embedded end spreads g over its element's nodes with the shape-function weights w_k:
// f_k -= w_k g, K_kl += w_k w_l (-dg/dx), rows w_k (-dg/dz)), with g = T u the pull on the end, u the unit vector to the adjacent path point (at l_1,
// Jacobian J_1 = d p_1 / dz), l the whole path length, T_l and T_v the tension's partial
// derivatives (central differences of the muscle's own tension curve) and c = d ldot / d l
// of the rule (1/h backward Euler, 2/h trapezoidal, 0 static). With damping, the change of
// ldot as the line turns (T_v u w' / l_1, w the relative velocity across the line) is left
// out: it is not symmetric, and the step system must be (Newton converges a little slower).
// A point force on one node of a tissue as soft as the tongue (C10 ~ 1 kPa) indents it by
// millimetres per 0.1 N; a muscle of more than ~1 N should end on several nodes (several
// muscles) or on a body.
#pragma once
#include <Simbody.h>

#include <deque>
#include <vector>

#include "fem/force_term.h"
#include "muscles/point_muscle.h"
#include "src/model/rigid_coupling.h"

namespace orosim::model {

class NodeMuscles : public fem::ForceTerm {
 public:
  struct End {
    const muscles::PointMuscle* muscle = nullptr;
    // The end's position is sum_k w_k x_{node_k}: one node with weight 1, or the shape
    // functions of the element an embedded end lies in (fem::EmbeddedPoint).
    std::vector<std::pair<int, double>> weights;
    muscles::ExternalPoint* point = nullptr;  // the muscle's path point at the end
  };
  // The ends must be the first or last point of their muscle's path.
  NodeMuscles(const RigidCoupling& coupling, const SimTK::MultibodySystem& system, SimTK::State& state, std::vector<End> ends);

  double add(const fem::Vector& x, fem::Vector& f, fem::SparseMatrix* K) override;
  void beginStep(double h, bool trapezoidal, const fem::Vector& xn, const fem::Vector& vn) override;
  bool conservative() const override { return false; }
  void couplingDerivative(const fem::Vector& x, std::vector<fem::CouplingRow>* rows) const override;

  // Puts the node ends at (x, v) outside a step (after a state is restored).
  void sync(const fem::Vector& x, const fem::Vector& v);
  const std::vector<End>& ends() const { return ends_; }
  // The tension of each end's muscle at the last evaluation (N).
  const std::vector<double>& tensions() const { return tension_; }

 private:
  struct Local {  // one end at a trial configuration
    double T = 0, dTdl = 0, l1 = 0;
    SimTK::Vec3 u{0};  // unit vector from the end to the adjacent path point
    int neighbour = -1;
  };
  fem::Vec3 endOf(const End& e, const fem::Vector& x) const;
  Local evaluate(std::size_t k, const fem::Vector& x) const;
  void place(const fem::Vector& x) const;  // the external points at x (and its rule velocity)

  const RigidCoupling& coupling_;
  const SimTK::MultibodySystem& system_;
  SimTK::State& s_;
  std::vector<End> ends_;
  double h_ = 0;
  bool trap_ = false;
  fem::Vector xn_, vn_;
  mutable std::vector<double> tension_;
};

}  // namespace orosim::model
