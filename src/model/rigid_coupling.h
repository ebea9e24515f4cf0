// The Simbody side of the monolithic FE + rigid-body step (fem/boundary_coupling.h): every
// mobility of the Simbody system (the model's mandible and hyoid and whatever MobilizedBody a
// user adds) is an unknown of the step; FE nodes attached to bodies follow their stations.
//
// Body equations per step, in the mobilities u with z the generalised displacement
// (q_{n+1} = q_n + N(q_n) z):
//   backward Euler   z = h u_{n+1}:            M (u - u_n)/h - F(q, u)             + J' Rc + G' lambda = 0
//   trapezoidal      z = h (u_n + u_{n+1})/2:  M (u - u_n)/h - (F(q_n,u_n) + F)/2 + J' Rc + G' lambda = 0
//   static           u = 0:                    -F(q, 0) + J' Rc + G' lambda = 0
// F is everything Simbody's force subsystem applies (gravity, muscles, springs, a user's
// custom forces) minus the velocity-dependent inertial forces, obtained from Simbody's
// inverse dynamics operator; Rc are the FE reactions at the attached nodes (applied to the
// bodies as point forces). The Jacobian dr/dz comes from central differences of that whole
// residual over z, so any Simbody Force, built-in or a user's, is linearised inside the step
// without it having to provide derivatives. Constraints are Simbody's holonomic ones (the
// TMJ, a user's joints), enforced at position level at the end of each step: no drift.
#pragma once
#include <Simbody.h>

#include <Eigen/Core>
#include <vector>

#include "fem/boundary_coupling.h"

namespace orosim::model {

struct NodeAttachment {
  int node;                    // FE node index
  SimTK::MobilizedBody body;   // body it rides on
  SimTK::Vec3 station;         // in the body frame
};

class RigidCoupling : public fem::BoundaryCoupling {
 public:
  // The system must be realised to Topology and `state` be its working State (realised to
  // Model, with Euler-angle or quaternion mobilisers as the caller chose). InputError when the
  // system has non-holonomic or acceleration-level constraints (not supported in the step).
  RigidCoupling(const SimTK::MultibodySystem& system, SimTK::State& state, std::vector<NodeAttachment> nodes);

  const std::vector<int>& drivenNodes() const override { return nodeIds_; }
  int numUnknowns() const override { return nu_; }
  void beginStep(double h, bool trapezoidal) override;
  Eigen::VectorXd predictor() const override;
  void setIncrement(const Eigen::VectorXd& z) override;
  Eigen::VectorXd drivenPositions() const override;
  Eigen::VectorXd drivenVelocities() const override;
  Eigen::MatrixXd drivenJacobian() const override;
  // d(station position)/dz at the trial configuration (3 x numUnknowns): a point fixed on a
  // body, e.g. a muscle's end (src/model/node_muscles.h).
  Eigen::MatrixXd stationJacobian(const SimTK::MobilizedBody& body, const SimTK::Vec3& station) const;
  void residual(const Eigen::VectorXd& Rc, const Eigen::VectorXd& lambda, Eigen::VectorXd* r, Eigen::MatrixXd* B) override;
  void constraints(Eigen::VectorXd* phi, Eigen::MatrixXd* G) const override;
  void endStep(const Eigen::VectorXd& z, const Eigen::VectorXd& lambda) override;
  std::vector<double> saveState() const override;
  void restoreState(const std::vector<double>& s) override;

  // After a step: the reaction the FE exerts on each body (force at the body origin and
  // moment about it, world frame) = the sum of the nodal forces -Rc and their moments.
  const std::vector<NodeAttachment>& attachments() const { return nodes_; }
  void setReactions(const Eigen::VectorXd& Rc) { lastRc_ = Rc; }
  const Eigen::VectorXd& reactions() const { return lastRc_; }
  SimTK::SpatialVec reactionOn(const SimTK::MobilizedBody& b) const;
  // Constraint multipliers of the last step (Simbody's sign: G' lambda is the constraint
  // force in the body equations' residual).
  const Eigen::VectorXd& multipliers() const { return lambda_; }
  double finiteDifferenceStep() const { return eps_; }
  void setFiniteDifferenceStep(double e) { eps_ = e; }

 private:
  Eigen::VectorXd bodyResidual(const Eigen::VectorXd& z, const Eigen::VectorXd& Rc, const Eigen::VectorXd& lambda);
  void applyIncrement(const Eigen::VectorXd& z);
  Eigen::MatrixXd incrementMap() const;  // du/dz at the trial configuration
  Eigen::MatrixXd stationsJacobian(const SimTK::Array_<SimTK::MobilizedBodyIndex>& bodies,
                                   const SimTK::Array_<SimTK::Vec3>& stations) const;
  SimTK::Vector generalisedForce(const SimTK::State& s) const;  // F(q, u)

  const SimTK::MultibodySystem& system_;
  const SimTK::SimbodyMatterSubsystem& matter_;
  SimTK::State& s_;
  std::vector<NodeAttachment> nodes_;
  std::vector<int> nodeIds_;
  int nu_ = 0, nq_ = 0, mp_ = 0;
  double h_ = 0;
  bool trap_ = false;
  SimTK::Vector q0_, u0_, F0_;
  double t0_ = 0;
  SimTK::State start_;  // the step's start, realised to Position (for N(q_n))
  Eigen::VectorXd zTrial_, lambda_, lastRc_;
  double eps_ = 1e-7;
};

}  // namespace orosim::model
