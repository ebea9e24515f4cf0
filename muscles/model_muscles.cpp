#include "muscles/model_muscles.h"

#include "src/core/error.h"

namespace orosim::muscles {

MuscleParams muscleParams(const core::PointMuscleSpec& m) {
  MuscleParams p;
  p.name = m.name;
  p.model = m.type == "thelen" ? MuscleModel::Thelen : MuscleModel::Peck;
  p.maxForce = m.maxForce;
  p.optLength = m.optLength;
  p.maxLength = m.maxLength;
  p.tendonRatio = m.tendonRatio;
  p.damping = m.damping;
  p.passiveFraction = m.passiveFraction;
  return p;
}

std::vector<std::unique_ptr<PointMuscle>> addModelMuscles(bodies::RigidSystem& rs, const core::ModelSpec& spec,
                                                          const ExternalEnd& external) {
  std::vector<std::unique_ptr<PointMuscle>> out;
  for (const core::PointMuscleSpec& m : spec.muscles) {
    if (!m.enabled) continue;
    auto point = [&](const core::MuscleEndpoint& e) -> PathPoint {
      if (!spec.component(e.body)) return {rs.body(e.body), rs.stationOf(e.body, e.point)};
      const ExternalPoint* p = external ? external(m, e) : nullptr;
      if (!p)
        throw InputError("muscle '" + m.name + "' ends on FE component '" + e.body +
                         "': only the coupled model (FE + bodies) can build it");
      return {rs.body("ground"), SimTK::Vec3(0), p};
    };
    std::vector<PathPoint> path = {point(m.origin)};
    for (const core::MuscleEndpoint& v : m.via) path.push_back({rs.body(v.body), rs.stationOf(v.body, v.point)});
    path.push_back(point(m.insertion));
    out.push_back(std::make_unique<PointMuscle>(rs.forces, path, muscleParams(m)));
  }
  return out;
}

}  // namespace orosim::muscles
