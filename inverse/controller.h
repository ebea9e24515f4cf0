// The inverse controller (the seeds' tracking controller): per time step, the exciter
// activations 0 <= a <= 1 that make the model's tracked points follow their measured
// trajectories, from a quadratic program on the coupled step's linearisation
//   min_a  wm/2 ||W (v* - v(a0) - H (a - a0))||^2 + wa/2 ||a||^2 + wd/2 ||(a - a_prev)/h||^2
// with v* = v_target + (x_target - x) / T (chase control), H the response of the targets'
// velocities to the activations, iterated with forward steps of the whole system until the
// activations settle ("iterating between inverse and forward dynamics").
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "fem/embedded_point.h"
#include "inverse/checkpoint.h"
#include "src/model/coupled_model.h"

namespace orosim::inverse {

using Vec3 = Eigen::Vector3d;

struct Target {
  enum class Kind { Tissue, Marker };
  std::string name;
  Kind kind = Kind::Tissue;
  std::unique_ptr<fem::EmbeddedPoint> point;  // Tissue: a material point of the tongue
  std::string marker;                         // Marker: a body marker of the model
  double weight = 1;
};

// How the controller reads target positions between samples.
//  - Linear: the chord between samples (velocity: the segment's slope, discontinuous at the
//    samples).
//  - Cubic (default): piecewise cubic Hermite through the samples with Bessel tangents (the
//    slope at a sample is that of the parabola through it and its two neighbours; one-sided
//    parabola at the ends). C1, local (four samples per segment, so one noisy sample moves
//    only its two neighbouring segments) and exact for quadratics. With tagged-MRI frames
//    every 30-40 ms, the chord of a 0.15 s gesture is off the path by up to a millimetre
//    between frames; this is what the controller otherwise chases.
enum class TargetInterpolation { Linear, Cubic };
const char* targetInterpolationName(TargetInterpolation kind);
// "linear" or "cubic"; InputError naming `where` otherwise.
TargetInterpolation parseTargetInterpolation(const std::string& name, const std::string& where);

// Target positions over time (m), one row per time, one column per target. Outside the
// sampled span the position is held (velocity zero).
struct Trajectories {
  std::vector<double> times;
  std::vector<std::vector<Vec3>> positions;  // [time][target]
  TargetInterpolation interpolation = TargetInterpolation::Cubic;
  Vec3 position(std::size_t target, double t) const;
  Vec3 velocity(std::size_t target, double t) const;
};

enum class QpSolver { Ipopt, BoxQp };

struct ControllerSettings {
  double trackingWeight = 1.0;       // wm (normalised, see docs/inverse.md)
  double activationWeight = 1e-4;    // wa
  double dampingWeight = 1e-9;       // wd (on the activation rate, s^2); with wm normalised
                                     // (n / ||W H||_F^2) the three terms are comparable
                                     // whatever the length unit (docs/inverse.md). Kept
                                     // below wa h^2 at h = 10 ms: a larger rate term holds
                                     // the combinations of activations the targets cannot
                                     // see at their previous values instead of letting wa
                                     // return them to zero (docs/inverse.md, "Defaults")
  double chaseTime = 0.01;           // T, s
  int maxIterations = 4;             // QP / forward-step iterations per step
  double tolerance = 2e-3;           // max |a change| between iterations
  QpSolver solver = QpSolver::Ipopt;
  // Safeguards: each QP moves an activation at most this far from the activations its
  // linearisation was taken at, and a forward step that fails (Newton) is retried with the
  // activation change halved, up to `maxBacktracks` times.
  double trustRadius = 0.25;
  int maxBacktracks = 4;
  // A QP answer whose forward step raises the step's true objective (the QP's f with the
  // stepped velocities) is halved towards the best iterate this many times before the
  // iteration stops at the best one.
  int lineSearchSteps = 2;
  // When a QP answer's whole line search is rejected, the QP is solved again about the same
  // iterate with a Levenberg-Marquardt term mu/2 ||a - a_it||^2, mu = dampingStart (against
  // the normalised tracking term's mean diagonal of about 1), then 10x, up to
  // `dampingRetries` times, before the step keeps its best iterate.
  int dampingRetries = 3;
  double dampingStart = 1e-3;
  // Per-exciter factors on wa (one per exciter, in the model's exciter order; empty: all 1).
  std::vector<double> exciterWeights;
  // true: later iterations of a step reuse the step's first linearisation (H and the
  // target Jacobian) and update only v(a) from each forward step (a chord iteration: one H
  // per step). Measured on the closed-loop test: it converges too slowly within
  // maxIterations (mean tracking error 0.13 mm against 0.018 mm with a fresh H per
  // iteration), so the default is a fresh H after every forward step.
  bool reuseResponse = false;
};

struct ControllerStep {
  double time = 0;
  std::vector<double> activations;
  int iterations = 0;
  double trackingError = 0;  // RMS distance of the targets to their trajectories after the step, m
  double maxError = 0;
  // Wall time split (s): forward steps, linearisation (H and target Jacobians), QP solves.
  double forwardSeconds = 0, linearisationSeconds = 0, qpSeconds = 0;
  int factorizations = 0;
  int backtracks = 0;  // forward steps retried with a smaller activation change
  int rejected = 0;    // forward steps whose activations raised the true objective (line search)
  int dampingRetries = 0;  // QPs solved again with a Levenberg-Marquardt term after a rejected line search
  int linearisations = 0;  // H evaluations this step
  // The QPs of this step: how many, and the worst first-order optimality of their answers,
  // the projected gradient (qpKktResidual) relative to the gradient at a = 0 (||c||_inf).
  int qpSolves = 0;
  double qpRelativeKkt = 0;
  int qpIterations = 0;
};

class InverseController {
 public:
  // The model must be initialised; targets and trajectories must agree in number.
  InverseController(model::CoupledModel& m, std::vector<Target> targets, Trajectories trajectories,
                    ControllerSettings settings = {});
  ~InverseController();
  // One controlled step of size h from the model's current state.
  ControllerStep step(double h);
  const std::vector<Target>& targets() const { return targets_; }
  // Current positions of the targets (m).
  std::vector<Vec3> targetPositions() const;
  // Velocity Jacobian of the targets (3 per target x model velocities) at the current state.
  Eigen::MatrixXd targetJacobian() const;
  const Trajectories& trajectories() const { return traj_; }
  const ControllerSettings& settings() const { return s_; }
  // The controller's own history (the previous step's activations, steps taken). With the
  // model's snapshot this is everything the next step depends on: a run restored from both
  // (a checkpoint) continues with the same numbers.
  ControllerState state() const { return {aPrev_, steps_}; }
  void restoreState(const ControllerState& s);

 private:
  Eigen::VectorXd targetVelocities(const Eigen::MatrixXd& J) const;

  model::CoupledModel& m_;
  std::vector<Target> targets_;
  Trajectories traj_;
  ControllerSettings s_;
  std::vector<double> aPrev_;
  int steps_ = 0;
  struct Solvers;
  std::unique_ptr<Solvers> solvers_;
};

}  // namespace orosim::inverse
