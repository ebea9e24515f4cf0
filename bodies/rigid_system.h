// The rigid part of a model on Simbody: movable bodies (mandible, hyoid, ...) as free
// mobilized bodies at their rest pose, fixed bodies welded to Ground, body markers, gravity,
// and the temporomandibular joints as constraints of each condyle on its articular eminence.
// Users extend it with any MobilizedBody, Constraint or Force through the plain Simbody API
// on `system`, `matter` and `forces`.
#pragma once
#include <Simbody.h>

#include <map>
#include <memory>
#include <string>

#include "bodies/unilateral_plane.h"
#include "src/core/model_file.h"

namespace orosim::bodies {

struct Marker {
  SimTK::MobilizedBody body;
  SimTK::Vec3 station;  // in the body frame
};

class RigidSystem {
 public:
  explicit RigidSystem(const core::ModelSpec& spec);
  RigidSystem(const RigidSystem&) = delete;
  RigidSystem& operator=(const RigidSystem&) = delete;

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::Gravity gravity;

  // A body by model name ("ground" and fixed bodies give Ground). InputError when unknown.
  const SimTK::MobilizedBody& body(const std::string& name) const;
  SimTK::MobilizedBody& updBody(const std::string& name);
  // The station of a world point (rest posture) in the frame of the named body.
  SimTK::Vec3 stationOf(const std::string& bodyName, const core::Vec3& worldPoint) const;
  const std::map<std::string, Marker>& markers() const { return markers_; }
  SimTK::Vec3 markerPosition(const SimTK::State& s, const std::string& name) const;
  const std::vector<SimTK::Constraint>& joints() const { return joints_; }
  // Penalty walls: bite contacts and unilateral TMJs, in the order of the spec's joints.
  const std::vector<std::unique_ptr<UnilateralPlane>>& walls() const { return walls_; }

 private:
  std::map<std::string, SimTK::MobilizedBody> bodies_;
  std::map<std::string, core::Vec3> restOrigin_;  // world position of each body frame at rest
  std::map<std::string, Marker> markers_;
  std::vector<SimTK::Constraint> joints_;
  std::vector<std::unique_ptr<UnilateralPlane>> walls_;
};

inline SimTK::Vec3 toSimTK(const core::Vec3& v) { return SimTK::Vec3(v[0], v[1], v[2]); }

}  // namespace orosim::bodies
