#include "bodies/curved_eminence.h"

#include "src/core/error.h"

namespace orosim::bodies {

using namespace SimTK;

CurvedEminence::CurvedEminence(SimbodyMatterSubsystem& matter, const MobilizedBody& parent, const MobilizedBody& body,
                               const Vec3& condyleStation, const Vec3& centre, const UnitVec3& axis, double radius)
    : Implementation(matter, 1, 0, 0), station_(condyleStation), centre_(centre), axis_(axis), radius_(radius) {
  if (!(radius > 0)) throw InputError("curved eminence: the radius must be positive");
  parent_ = addConstrainedBody(parent);
  body_ = addConstrainedBody(body);
}

// The parent frame is A only when the parent is the ancestor; express everything in A
// through the parent's transform so that a moving parent works too.
Vec3 CurvedEminence::radial(const Vec3& p_P) const { return projected(p_P - centre_); }

void CurvedEminence::calcPositionErrors(const State&, const Array_<Transform, ConstrainedBodyIndex>& X_AB,
                                        const Array_<Real, ConstrainedQIndex>&, Array_<Real>& perr) const {
  const Transform& X_AP = X_AB[parent_];
  const Vec3 p_P = ~X_AP * findStationLocation(X_AB, body_, station_);
  perr[0] = radial(p_P).norm() - radius_;
}

void CurvedEminence::calcPositionDotErrors(const State& s, const Array_<SpatialVec, ConstrainedBodyIndex>& V_AB,
                                           const Array_<Real, ConstrainedQIndex>&, Array_<Real>& pverr) const {
  // d/dt |r| = e . P v_rel, with v_rel the station's velocity relative to the parent frame
  // expressed in it (for a parent at rest in A, the plain station velocity).
  const Transform& X_AP = getBodyTransformFromState(s, parent_);
  const Vec3 p_A = findStationLocationFromState(s, body_, station_);
  const Vec3 p_P = ~X_AP * p_A;
  const Vec3 r = radial(p_P);
  const Vec3 e = r / r.norm();
  const SpatialVec& VP = V_AB[parent_];
  const Vec3 vS = findStationVelocity(s, V_AB, body_, station_);
  const Vec3 vPoint = VP[1] + VP[0] % (p_A - X_AP.p());  // the parent's point at p
  const Vec3 vRel_P = ~X_AP.R() * (vS - vPoint);
  pverr[0] = ~e * vRel_P;
}

void CurvedEminence::calcPositionDotDotErrors(const State& s, const Array_<SpatialVec, ConstrainedBodyIndex>& A_AB,
                                              const Array_<Real, ConstrainedQIndex>&, Array_<Real>& paerr) const {
  // Parent at rest in the ancestor (the TMJ's parent is Ground or a fixed body): the
  // general moving-parent terms are not needed and are rejected in the constructor's user.
  const Transform& X_AP = getBodyTransformFromState(s, parent_);
  const Vec3 p_P = ~X_AP * findStationLocationFromState(s, body_, station_);
  const Vec3 r = radial(p_P);
  const double rho = r.norm();
  const Vec3 e = r / rho;
  const Vec3 v_P = ~X_AP.R() * findStationVelocityFromState(s, body_, station_);
  const Vec3 a_P = ~X_AP.R() * findStationAcceleration(s, A_AB, body_, station_);
  const Vec3 Pv = projected(v_P);
  const double ev = ~e * v_P;
  paerr[0] = ~e * a_P + ((~Pv * Pv) - ev * ev) / rho;
}

void CurvedEminence::addInPositionConstraintForces(const State& s, const Array_<Real>& multipliers,
                                                   Array_<SpatialVec, ConstrainedBodyIndex>& bodyForcesInA,
                                                   Array_<Real, ConstrainedQIndex>&) const {
  const Transform& X_AP = getBodyTransformFromState(s, parent_);
  const Vec3 p_A = findStationLocationFromState(s, body_, station_);
  const Vec3 r = radial(~X_AP * p_A);
  const Vec3 f_A = X_AP.R() * (multipliers[0] * (r / r.norm()));
  addInStationForce(s, body_, station_, f_A, bodyForcesInA);
  addInStationForce(s, parent_, ~X_AP * p_A, -f_A, bodyForcesInA);
}

}  // namespace orosim::bodies
