#include "muscles/point_muscle.h"

#include <algorithm>
#include <stdexcept>

#include "muscles/muscle_curves.h"
#include "src/core/error.h"

namespace orosim::muscles {

using namespace SimTK;

class PointMuscle::MuscleForceImpl : public Force::Custom::Implementation {
 public:
  MuscleForceImpl(GeneralForceSubsystem& f, std::vector<PathPoint> path, MuscleParams p)
      : forces_(f), path_(std::move(path)), p_(std::move(p)) {
    if (path_.size() < 2) throw InputError("muscle '" + p_.name + "': a path needs at least two points");
    if (!(p_.maxForce > 0) || !(p_.optLength > 0) || !(p_.maxLength > p_.optLength))
      throw InputError("muscle '" + p_.name + "': expected max_force > 0 and max_length > opt_length > 0");
    if (p_.tendonRatio < 0 || p_.tendonRatio >= 1) throw InputError("muscle '" + p_.name + "': tendon ratio must be in [0, 1)");
  }

  const MuscleParams& params() const { return p_; }
  const std::vector<PathPoint>& path() const { return path_; }

  void realizeTopology(State& s) const override {
    actIndex_ = forces_.allocateDiscreteVariable(s, Stage::Dynamics, new Value<Real>(0.0));
    if (p_.activationDynamics) zIndex_ = forces_.allocateZ(s, Vector(1, p_.minActivation));
  }

  void realizeAcceleration(const State& s) const override {
    if (!p_.activationDynamics) return;
    const double u = excitation(s), a = activation(s);
    const double tau = u > a ? p_.tauActivation : p_.tauDeactivation;
    forces_.updZDot(s)[zIndex_] = (u - a) / tau;
  }

  double excitation(const State& s) const { return Value<Real>::downcast(forces_.getDiscreteVariable(s, actIndex_)); }
  double activation(const State& s) const {
    if (!p_.activationDynamics) return excitation(s);
    return std::clamp(forces_.getZ(s)[zIndex_], 0.0, 1.0);
  }
  void setExcitation(State& s, double a) const {
    if (!(a >= 0 && a <= 1)) throw InputError("muscle '" + p_.name + "': activation " + std::to_string(a) + " is outside [0, 1]");
    Value<Real>::updDowncast(forces_.updDiscreteVariable(s, actIndex_)) = a;
  }

  double length(const State& s) const {
    double l = 0;
    for (std::size_t k = 0; k + 1 < path_.size(); ++k) l += (point(s, k + 1) - point(s, k)).norm();
    return l;
  }
  double speed(const State& s) const {
    double v = 0;
    for (std::size_t k = 0; k + 1 < path_.size(); ++k) {
      const Vec3 d = point(s, k + 1) - point(s, k);
      const Vec3 dv = velocity(s, k + 1) - velocity(s, k);
      v += dot(d, dv) / d.norm();
    }
    return v;
  }

  double tension(double l, double ldot, double a) const {
    double F = 0;
    if (p_.model == MuscleModel::Peck) {
      const double lhat = (l - p_.optLength * p_.tendonRatio) / (p_.optLength * (1 - p_.tendonRatio));
      F = p_.maxForce * (a * peckActive(lhat) + p_.passiveFraction * peckPassive(l, p_.optLength, p_.maxLength));
    } else {
      const double tendon = p_.tendonRatio * p_.optLength, fibreOpt = p_.optLength - tendon;
      const double lt = (l - tendon) / fibreOpt, vt = ldot / (p_.maxVelocity * fibreOpt);
      F = p_.maxForce * (a * thelenActive(lt) * thelenForceVelocity(vt) + thelenPassive(lt));
    }
    F += p_.damping * ldot;
    return std::max(F, 0.0);  // a muscle only pulls
  }

  void calcForce(const State& s, Vector_<SpatialVec>& bodyForces, Vector_<Vec3>&, Vector&) const override {
    const double F = tension(length(s), speed(s), activation(s));
    if (F == 0) return;
    for (std::size_t k = 0; k + 1 < path_.size(); ++k) {
      const Vec3 d = point(s, k + 1) - point(s, k);
      const Vec3 f = F * d / d.norm();  // pulls point k towards k+1 and k+1 towards k
      if (!path_[k].external) path_[k].body.applyForceToBodyPoint(s, path_[k].station, f, bodyForces);
      if (!path_[k + 1].external) path_[k + 1].body.applyForceToBodyPoint(s, path_[k + 1].station, -f, bodyForces);
    }
  }
  Real calcPotentialEnergy(const State&) const override { return 0; }  // not conservative

 private:
  Vec3 point(const State& s, std::size_t k) const {
    const PathPoint& p = path_[k];
    return p.external ? p.external->position : p.body.findStationLocationInGround(s, p.station);
  }
  Vec3 velocity(const State& s, std::size_t k) const {
    const PathPoint& p = path_[k];
    return p.external ? p.external->velocity : p.body.findStationVelocityInGround(s, p.station);
  }

  GeneralForceSubsystem& forces_;
  std::vector<PathPoint> path_;
  MuscleParams p_;
  mutable DiscreteVariableIndex actIndex_;
  mutable ZIndex zIndex_;
};

PointMuscle::PointMuscle(GeneralForceSubsystem& forces, const std::vector<PathPoint>& path, const MuscleParams& p)
    : Force::Custom(forces, new MuscleForceImpl(forces, path, p)) {}

const PointMuscle::MuscleForceImpl& PointMuscle::impl() const { return dynamic_cast<const MuscleForceImpl&>(getImplementation()); }
const MuscleParams& PointMuscle::params() const { return impl().params(); }
const std::vector<PathPoint>& PointMuscle::path() const { return impl().path(); }
void PointMuscle::setActivation(State& s, double a) const { impl().setExcitation(s, a); }
double PointMuscle::getActivation(const State& s) const { return impl().activation(s); }
double PointMuscle::getExcitation(const State& s) const { return impl().excitation(s); }
double PointMuscle::getLength(const State& s) const { return impl().length(s); }
double PointMuscle::getLengtheningSpeed(const State& s) const { return impl().speed(s); }
double PointMuscle::getTension(const State& s) const {
  return impl().tension(impl().length(s), impl().speed(s), impl().activation(s));
}
double PointMuscle::tension(double l, double ldot, double a) const { return impl().tension(l, ldot, a); }

}  // namespace orosim::muscles
