// Curved articular eminence for the TMJ: the condyle point of a body slides on a circular
// cylinder whose axis is lateral (the world y axis made perpendicular to the eminence
// normal). The cylinder passes through the rest condyle tangent to the inclined eminence
// plane there, with its axis a distance `radius` on the inner (-normal) side, so the
// condylar path is the eminence plane's slope at rest and steepens as the condyle moves
// forward and down (the dome of the glenoid fossa onto the posterior slope of the
// eminence). One holonomic equation, phi = |P (p - C)| - R, with P the projection
// perpendicular to the axis, as a Simbody Constraint::Custom, so Simbody supplies its
// Jacobian to the coupled step like any built-in constraint.
#pragma once
#include <Simbody.h>

namespace orosim::bodies {

class CurvedEminence : public SimTK::Constraint::Custom::Implementation {
 public:
  // `parent` carries the eminence (usually Ground), `body` the condyle at station
  // `condyleStation` (body frame). `centre`, `axis` (unit) and `radius` (m) describe the
  // cylinder in the parent's frame.
  CurvedEminence(SimTK::SimbodyMatterSubsystem& matter, const SimTK::MobilizedBody& parent, const SimTK::MobilizedBody& body,
                 const SimTK::Vec3& condyleStation, const SimTK::Vec3& centre, const SimTK::UnitVec3& axis, double radius);
  Implementation* clone() const override { return new CurvedEminence(*this); }

  void calcPositionErrors(const SimTK::State& s, const SimTK::Array_<SimTK::Transform, SimTK::ConstrainedBodyIndex>& X_AB,
                          const SimTK::Array_<SimTK::Real, SimTK::ConstrainedQIndex>& q, SimTK::Array_<SimTK::Real>& perr) const override;
  void calcPositionDotErrors(const SimTK::State& s, const SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>& V_AB,
                             const SimTK::Array_<SimTK::Real, SimTK::ConstrainedQIndex>& qdot,
                             SimTK::Array_<SimTK::Real>& pverr) const override;
  void calcPositionDotDotErrors(const SimTK::State& s, const SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>& A_AB,
                                const SimTK::Array_<SimTK::Real, SimTK::ConstrainedQIndex>& qdotdot,
                                SimTK::Array_<SimTK::Real>& paerr) const override;
  void addInPositionConstraintForces(const SimTK::State& s, const SimTK::Array_<SimTK::Real>& multipliers,
                                     SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>& bodyForcesInA,
                                     SimTK::Array_<SimTK::Real, SimTK::ConstrainedQIndex>& qForces) const override;

 private:
  // Parent-frame geometry of the station at a configuration: r = P (p - C) and its length.
  SimTK::Vec3 radial(const SimTK::Vec3& p_A) const;
  SimTK::Vec3 projected(const SimTK::Vec3& v) const { return v - (~axis_ * v) * axis_; }

  SimTK::ConstrainedBodyIndex parent_, body_;
  SimTK::Vec3 station_, centre_;
  SimTK::UnitVec3 axis_;
  double radius_;
};

}  // namespace orosim::bodies
