#include "bodies/unilateral_plane.h"

#include "src/core/error.h"

namespace orosim::bodies {

using namespace SimTK;

class UnilateralPlane::Impl : public Force::Custom::Implementation {
 public:
  Impl(const MobilizedBody& pb, const Vec3& p, const UnitVec3& n, const MobilizedBody& b, const Vec3& st, double k, double c)
      : planeBody(pb), point(p), normal(n), body(b), station(st), k(k), c(c) {}

  double gap(const State& s) const {
    const Vec3 x = body.findStationLocationInGround(s, station);
    const Vec3 p = planeBody.findStationLocationInGround(s, point);
    const Vec3 n = planeBody.getBodyRotation(s) * normal;
    return dot(x - p, n);
  }
  Vec3 contactForce(const State& s) const {
    const Vec3 x = body.findStationLocationInGround(s, station);
    const Vec3 p = planeBody.findStationLocationInGround(s, point);
    const Vec3 n = planeBody.getBodyRotation(s) * normal;
    const double g = dot(x - p, n);
    if (g >= 0) return Vec3(0);
    const Vec3 vx = body.findStationVelocityInGround(s, station);
    const Vec3 vp = planeBody.findStationVelocityInGround(s, planeBody.findStationAtGroundPoint(s, x));
    const double approach = std::min(0.0, dot(vx - vp, n));  // only resists approach
    return (k * (-g) - c * approach) * n;
  }
  void calcForce(const State& s, Vector_<SpatialVec>& bodyForces, Vector_<Vec3>&, Vector&) const override {
    const Vec3 f = contactForce(s);
    if (f == Vec3(0)) return;
    const Vec3 x = body.findStationLocationInGround(s, station);
    body.applyForceToBodyPoint(s, station, f, bodyForces);
    planeBody.applyForceToBodyPoint(s, planeBody.findStationAtGroundPoint(s, x), -f, bodyForces);
  }
  Real calcPotentialEnergy(const State& s) const override {
    const double g = gap(s);
    return g < 0 ? 0.5 * k * g * g : 0.0;
  }
  bool dependsOnlyOnPositions() const override { return c == 0; }

  MobilizedBody planeBody;
  Vec3 point;
  UnitVec3 normal;
  MobilizedBody body;
  Vec3 station;
  double k, c;
};

UnilateralPlane::UnilateralPlane(GeneralForceSubsystem& forces, const MobilizedBody& planeBody, const Vec3& planePoint,
                                 const UnitVec3& normal, const MobilizedBody& body, const Vec3& station, double stiffness,
                                 double damping)
    : Force::Custom(forces, new Impl(planeBody, planePoint, normal, body, station, stiffness, damping)) {
  if (!(stiffness > 0) || !(damping >= 0)) throw InputError("unilateral plane: stiffness must be positive and damping non-negative");
}

const UnilateralPlane::Impl& UnilateralPlane::impl() const { return dynamic_cast<const Impl&>(getImplementation()); }

double UnilateralPlane::gap(const State& s) const { return impl().gap(s); }

double UnilateralPlane::force(const State& s) const { return impl().contactForce(s).norm(); }

}  // namespace orosim::bodies
