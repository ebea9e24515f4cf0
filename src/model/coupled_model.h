// The coupled mechanical model of a model file: the FE tongue, the rigid mandible and hyoid
// on Simbody with the TMJ constraints and point-to-point muscles, the exciters that drive
// both, and the attachments that tie tongue nodes to bodies. One implicit step advances all
// of it together (FE DOFs, body mobilities and constraint multipliers in one Newton solve,
// see fem/boundary_coupling.h and src/model/rigid_coupling.h).
//
// Two phases: construct, then (optionally) extend the Simbody system through rigid() with
// any MobilizedBody, Constraint or Force of the plain Simbody API, then initialize() (step()
// calls it on first use). After initialisation the topology is frozen.
#pragma once
#include <Simbody.h>

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bodies/rigid_system.h"
#include "fem/fe_model.h"
#include "fem/fe_solver.h"
#include "muscles/exciters.h"
#include "muscles/point_muscle.h"
#include "src/core/model_loader.h"
#include "src/model/rigid_coupling.h"

namespace orosim::model {

class PalateContact;
class NodeMuscles;

// Gravity by posture, with the model file's magnitude: "upright" (the model file's vector),
// "supine" (MRI: -x, the head lying on its back) or "off". InputError for other names.
std::optional<core::Vec3> gravityForPosture(const std::string& posture, const core::Vec3& modelGravity);

struct CoupledOptions {
  // Modified Newton by default: the coupled step keeps a factorisation (and its Schur
  // complement) across Newton iterations and augmented-Lagrangian solves of one step while
  // each iteration still reduces the residual 4x (bench/bench_coupled.cpp compares both).
  fem::SolverSettings solver = [] {
    fem::SolverSettings s;
    s.reuseFactorization = true;
    return s;
  }();
  std::optional<core::Vec3> gravity;  // overrides the model file's (e.g. supine: (-g, 0, 0))
  bool eulerAngles = true;            // Euler-angle free mobilisers (no quaternion drift in q = q_n + N z)
  bool contact = false;               // tongue-palate contact (penalty inside the step)
  double contactStiffness = 0;        // N/m per node; 0: from the tissue stiffness (see contact.h)
};

struct StepStats {
  int newtonIterations = 0, factorizations = 0, retries = 0, augmentedIterations = 0;
  double residual = 0;
  double volumeError = 0;
  double constraintError = 0;  // max |phi| of the TMJ (and user) constraints after the step, m
  double wallSeconds = 0;
};

class CoupledModel {
 public:
  explicit CoupledModel(const core::LoadedModel& model, const CoupledOptions& o = {});
  ~CoupledModel();
  CoupledModel(const CoupledModel&) = delete;
  CoupledModel& operator=(const CoupledModel&) = delete;

  // Extension phase (before initialize): the Simbody system and its subsystems.
  bodies::RigidSystem& rigid() { return *rigid_; }
  const bodies::RigidSystem& rigid() const { return *rigid_; }
  void initialize();
  bool initialized() const { return initialized_; }

  const core::ModelSpec& spec() const { return spec_; }
  fem::FeModel& tongue() { return *fe_; }
  const fem::FeModel& tongue() const { return *fe_; }
  const std::string& tongueName() const { return feName_; }
  fem::FeSolver& solver() { return *solver_; }
  const fem::FeSolver& solver() const { return *solver_; }
  RigidCoupling& coupling() { return *coupling_; }
  SimTK::State& state() { return state_; }
  const SimTK::State& state() const { return state_; }
  const muscles::ExciterSet& exciters() const { return *exciters_; }
  const std::vector<std::unique_ptr<muscles::PointMuscle>>& muscles() const { return muscles_; }
  PalateContact* contact() { return contact_.get(); }
  // The FE side of the point muscles that end on tongue nodes (nullptr when none do).
  NodeMuscles* nodeMuscles() { return nodeMuscles_.get(); }

  // Sets the exciter activations (one per exciter, in [0, 1]) and advances by h.
  StepStats step(double h, const std::vector<double>& activations);
  StepStats step(double h) { return step(h, activations_); }
  const std::vector<double>& activations() const { return activations_; }
  void setActivations(const std::vector<double>& a);
  double time() const { return solver_->time(); }

  // The whole mechanical state (FE positions, velocities, pressure multipliers, bodies,
  // activations, time), to go back to: e.g. to try a step with other activations.
  struct Snapshot {
    fem::Vector x, v;
    double t = 0;
    std::vector<double> pressure, bodies, activations, auxiliary;  // auxiliary: Simbody's z
    fem::FeSolver::Cache cache;
    fem::Vector couplingMultipliers;  // the FE solver's coupling multipliers (the next step's start)
  };
  Snapshot snapshot() const;
  void restore(const Snapshot& s);

  // Linearisation of the last step: column k is the change of the end-of-step velocities
  // per unit activation of exciter k (rows: the FE DOFs, 3 per node, then the body
  // mobilities u), from the step's factorised system (one bordered back-solve with a column
  // per exciter; pressure multipliers held). This is H of the inverse controller.
  Eigen::MatrixXd excitationResponse();
  void setResponsePenaltyScale(double s) { responsePenaltyScale_ = s; }
  // The same linearisation for the gravity acceleration: the change of the end-of-step
  // velocities per unit change of gravity (m/s^2) along `direction` (normalised), applied to
  // the tongue and the bodies over the whole step (the signature of a "gravity missing"
  // candidate for the diagnosis). Backward Euler only (a trapezoidal step's start-of-step
  // body forces hold the old gravity).
  Eigen::VectorXd gravityResponse(const core::Vec3& direction);
  // Gravity (m/s^2) for the tongue and the bodies from the next step on.
  void setGravity(const core::Vec3& g);
  // The same for a relative change of the tongue's matrix stiffness (FeModel::setMatrixScale):
  // the change of the end-of-step velocities per unit change of log(scale), the signature of
  // a "passive stiffness wrong" candidate. Backward Euler only (as gravityResponse).
  Eigen::VectorXd stiffnessResponse();
  // The tongue's matrix stiffness scale from the next step on (1: the model file's).
  void setMatrixScale(double s);
  const core::Vec3& gravity() const { return spec_.gravity; }
  int numVelocities() const { return fe_->numDofs() + state_.getNU(); }

  // Outputs.
  SimTK::Vec3 markerPosition(const std::string& name) const;
  SimTK::Vec3 markerVelocity(const std::string& name) const;
  SimTK::Transform bodyPose(const std::string& name) const;
  // Reaction the tongue exerts on a body (moment about the body origin, force), world frame.
  SimTK::SpatialVec reactionOn(const std::string& body) const;
  // Total mechanical energy: FE kinetic + stored - gravity work (relative to rest) plus the
  // bodies' kinetic and Simbody potential energy (gravity, springs).
  double energy() const;
  double constraintError() const;
  const std::vector<int>& fixedNodes() const { return fixedNodes_; }

 private:
  void prepareResponse();  // the factorised system the responses back-solve with
  // The last step's size for the response `what`: InputError before any step, and with the
  // trapezoidal rule when `trapezoidalReason` says why that response does not hold for it.
  double responseStep(const std::string& what, const char* trapezoidalReason);
  // The end-of-step velocities' change (FE DOFs, then mobilities; a column per right-hand
  // side) for minus the residuals' derivatives dRf (FE DOFs) and dRz (mobilities).
  Eigen::MatrixXd velocityResponse(const Eigen::MatrixXd& dRf, const Eigen::MatrixXd& dRz) const;
  core::ModelSpec spec_;
  std::string feName_;
  std::unique_ptr<bodies::RigidSystem> rigid_;
  std::vector<std::unique_ptr<muscles::PointMuscle>> muscles_;
  std::unique_ptr<fem::FeModel> fe_;
  std::unique_ptr<fem::FeSolver> solver_;
  std::unique_ptr<RigidCoupling> coupling_;
  std::unique_ptr<muscles::ExciterSet> exciters_;
  std::unique_ptr<PalateContact> contact_;
  // Muscle ends on tongue nodes: the points the Simbody muscles see (kept at the nodes by
  // nodeMuscles_), with their muscle (by name until the muscles exist) and node.
  std::deque<muscles::ExternalPoint> nodePoints_;
  struct NodeEnd {
    std::string muscle;
    std::vector<std::pair<int, double>> weights;  // node and weight (one node, or an element's shape functions)
    muscles::ExternalPoint* point;
  };
  std::vector<NodeEnd> nodeEnds_;
  std::unique_ptr<NodeMuscles> nodeMuscles_;
  std::vector<NodeAttachment> attachments_;
  std::vector<int> fixedNodes_;
  SimTK::State state_;
  std::vector<double> activations_;
  CoupledOptions options_;
  core::TriMesh palate_;
  bool initialized_ = false;
  double lastStep_ = 0;
  void advanceAuxiliaryStates(double h);
  double responsePenaltyScale_ = 100;
  std::vector<std::vector<int>> exciterElements_;  // per exciter: the elements of its bundles (sorted)
};

}  // namespace orosim::model
