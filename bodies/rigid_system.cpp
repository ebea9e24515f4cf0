#include "bodies/rigid_system.h"

#include "bodies/curved_eminence.h"
#include "src/core/error.h"

namespace orosim::bodies {

using namespace SimTK;

RigidSystem::RigidSystem(const core::ModelSpec& spec)
    : gravity(forces, matter, UnitVec3(spec.gravity.norm() > 0 ? toSimTK(spec.gravity) : Vec3(0, 0, -1)),
              spec.gravity.norm()) {
  bodies_["ground"] = matter.Ground();
  restOrigin_["ground"] = core::Vec3::Zero();
  for (const core::BodySpec& b : spec.bodies) {
    if (b.fixed) {
      bodies_[b.name] = matter.Ground();
      restOrigin_[b.name] = core::Vec3::Zero();
      continue;
    }
    // Body frame at the centre of mass with world-aligned axes at the rest posture.
    const Mat33 I(b.inertia(0, 0), b.inertia(0, 1), b.inertia(0, 2), b.inertia(1, 0), b.inertia(1, 1), b.inertia(1, 2),
                  b.inertia(2, 0), b.inertia(2, 1), b.inertia(2, 2));
    const Body::Rigid rigid(MassProperties(b.mass, Vec3(0), Inertia(I)));
    MobilizedBody::Free mob(matter.Ground(), Transform(toSimTK(b.com)), rigid, Transform());
    bodies_[b.name] = mob;
    restOrigin_[b.name] = b.com;
  }
  for (const core::BodySpec& b : spec.bodies)
    for (const core::MarkerSpec& m : b.markers) markers_[m.name] = {body(b.name), stationOf(b.name, m.position)};
  for (const core::JointSpec& j : spec.joints) {
    if (j.type == "bite") {
      // Each contact point stays on the normal's side of the plane through its rest position.
      for (const core::Vec3& p : j.points)
        walls_.push_back(std::make_unique<UnilateralPlane>(forces, body(j.parent), stationOf(j.parent, p),
                                                           UnitVec3(toSimTK(j.normal)), body(j.body), stationOf(j.body, p),
                                                           j.stiffness, j.damping));
      continue;
    }
    if (j.type != "tmj") throw InputError("model: joint '" + j.name + "': unsupported type '" + j.type + "'");
    const UnitVec3 n(toSimTK(j.eminenceNormal));
    if (j.surface == "curved") {
      if (j.unilateral)
        throw InputError("model: joint '" + j.name + "': a unilateral TMJ needs surface \"plane\" (the curved eminence is bilateral)");
      if (j.parent != "ground" && body(j.parent).getMobilizedBodyIndex() != GroundIndex)
        throw InputError("model: joint '" + j.name + "': a curved eminence must be on ground or a fixed body");
      // Cylinder axis: lateral (world y made perpendicular to the normal); centre on the
      // inner side, so that the path has the plane's slope at rest and steepens forward.
      const Vec3 y(0, 1, 0);
      const UnitVec3 axis(y - (~y * n) * Vec3(n));
      const Vec3 centre = toSimTK(j.condyle) - j.eminenceRadius * Vec3(n);
      joints_.push_back(Constraint::Custom(
          new CurvedEminence(matter, matter.Ground(), body(j.body), stationOf(j.body, j.condyle), centre, axis, j.eminenceRadius)));
      continue;
    }
    if (j.unilateral) {
      // The condyle may drop away from the eminence (below its plane) but not rise into it.
      walls_.push_back(std::make_unique<UnilateralPlane>(forces, body(j.parent), stationOf(j.parent, j.condyle), UnitVec3(-n),
                                                         body(j.body), stationOf(j.body, j.condyle), j.stiffness, j.damping));
      continue;
    }
    const double height = j.eminenceNormal.dot(j.condyle - restOrigin_.at(j.parent == "ground" ? "ground" : j.parent));
    joints_.push_back(Constraint::PointInPlane(updBody(j.parent), n, height, updBody(j.body), stationOf(j.body, j.condyle)));
  }
}

const MobilizedBody& RigidSystem::body(const std::string& name) const {
  auto it = bodies_.find(name);
  if (it == bodies_.end()) throw InputError("model: '" + name + "' is not ground or a body");
  return it->second;
}

MobilizedBody& RigidSystem::updBody(const std::string& name) {
  auto it = bodies_.find(name);
  if (it == bodies_.end()) throw InputError("model: '" + name + "' is not ground or a body");
  return it->second;
}

Vec3 RigidSystem::stationOf(const std::string& name, const core::Vec3& p) const {
  body(name);
  return toSimTK(p - restOrigin_.at(name));
}

Vec3 RigidSystem::markerPosition(const State& s, const std::string& name) const {
  auto it = markers_.find(name);
  if (it == markers_.end()) throw InputError("model: '" + name + "' is not a marker");
  return it->second.body.findStationLocationInGround(s, it->second.station);
}

}  // namespace orosim::bodies
