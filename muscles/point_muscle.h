// Point-to-point Hill-type muscles as Simbody forces (an ordinary SimTK::Force, so it works
// with any MobilizedBody, Constraint or integrator a user adds). The path runs through an
// origin, optional via points and an insertion, each a station on a mobilized body (Ground
// for the skull). The tension F >= 0 pulls every path point towards its neighbours.
//   Peck:   F = Fmax (a fa(lhat) + pf fp(l)) + d ldot
//   Thelen: F = Fmax (a fl(lt) fv(vt) + fp(lt)) + d ldot   (rigid tendon)
// The activation a lives in the State: a discrete variable set by setActivation, or, with
// activation dynamics on, a continuous state driven by the excitation u:
// da/dt = (u - a) / tau, tau = tau_act (u > a) or tau_deact.
#pragma once
#include <Simbody.h>

#include <string>
#include <vector>

namespace orosim::muscles {

enum class MuscleModel { Peck, Thelen };

struct MuscleParams {
  std::string name;
  MuscleModel model = MuscleModel::Peck;
  double maxForce = 0;         // N
  double optLength = 0;        // m: optimal musculotendon length (Peck) / optimal fibre + tendon (Thelen)
  double maxLength = 0;        // m
  double tendonRatio = 0;      // tendon slack length / optimal length
  double damping = 0;          // N s/m
  double passiveFraction = 0.015;  // Peck: passive force at maxLength / Fmax
  double maxVelocity = 10;     // Thelen: optimal fibre lengths per second
  bool activationDynamics = false;
  double tauActivation = 0.015, tauDeactivation = 0.050, minActivation = 0.0;
};

// A path point that is not on a Simbody body (an FE node): whoever owns it keeps its world
// position and velocity current, and applies the muscle's pull there itself (the muscle
// applies body forces at body points only; src/model/node_muscles.h does the FE side).
struct ExternalPoint {
  SimTK::Vec3 position{0}, velocity{0};
};

struct PathPoint {
  SimTK::MobilizedBody body;
  SimTK::Vec3 station;  // in the body frame
  const ExternalPoint* external = nullptr;  // when set, the point is that one (body unused)
};

class PointMuscle : public SimTK::Force::Custom {
 public:
  PointMuscle(SimTK::GeneralForceSubsystem& forces, const std::vector<PathPoint>& path, const MuscleParams& p);

  const MuscleParams& params() const;
  const std::vector<PathPoint>& path() const;
  // Activation (or, with activation dynamics, the excitation) in [0, 1] for this State.
  void setActivation(SimTK::State& s, double a) const;
  double getActivation(const SimTK::State& s) const;
  double getExcitation(const SimTK::State& s) const;
  double getLength(const SimTK::State& s) const;            // realised to Position
  double getLengtheningSpeed(const SimTK::State& s) const;  // realised to Velocity
  double getTension(const SimTK::State& s) const;           // realised to Velocity
  // Tension as a function of length, speed and activation (for tests and for the coupled
  // step's linearisation).
  double tension(double length, double speed, double activation) const;

  class MuscleForceImpl;

 private:
  const MuscleForceImpl& impl() const;
};

}  // namespace orosim::muscles
