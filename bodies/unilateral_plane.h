// A unilateral plane contact as a Simbody force: a station on a body may not cross a plane
// fixed in another body (Ground for the skull); when it does, a penalty force k * depth
// along the plane normal (plus a damping c * approach speed while in contact) pushes it
// back. Used for the bite (occlusion) and for the unilateral TMJ, where the condyle may
// drop away from its eminence but not rise into it. As an ordinary Simbody force it is
// linearised inside the coupled implicit step like any other, so a stiff wall stays stable.
#pragma once
#include <Simbody.h>

namespace orosim::bodies {

class UnilateralPlane : public SimTK::Force::Custom {
 public:
  // `normal` (in `planeBody`'s frame, unit) points to the allowed side of the plane through
  // `planePoint` (in `planeBody`'s frame); `station` is on `body`. stiffness N/m, damping N s/m.
  UnilateralPlane(SimTK::GeneralForceSubsystem& forces, const SimTK::MobilizedBody& planeBody, const SimTK::Vec3& planePoint,
                  const SimTK::UnitVec3& normal, const SimTK::MobilizedBody& body, const SimTK::Vec3& station,
                  double stiffness, double damping = 0);
  // Signed distance of the station to the plane (m): negative when it has crossed it.
  double gap(const SimTK::State& s) const;
  // Magnitude of the contact force (N), 0 when apart.
  double force(const SimTK::State& s) const;

  class Impl;

 private:
  const Impl& impl() const;
};

}  // namespace orosim::bodies
