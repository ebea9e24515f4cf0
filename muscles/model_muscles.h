// The point-to-point muscles of a model file on a RigidSystem.
#pragma once
#include <functional>
#include <memory>
#include <vector>

#include "bodies/rigid_system.h"
#include "muscles/point_muscle.h"
#include "src/core/model_file.h"

namespace orosim::muscles {

MuscleParams muscleParams(const core::PointMuscleSpec& m);
// Where a muscle end on an FE component (MuscleEndpoint::node) is kept: the caller owns the
// point and updates it (src/model/coupled_model.cpp).
using ExternalEnd = std::function<const ExternalPoint*(const core::PointMuscleSpec&, const core::MuscleEndpoint&)>;
// One PointMuscle per enabled muscle of the spec, in spec order. Without `external`, a
// muscle ending on an FE component is an InputError (only the coupled model can drive it).
std::vector<std::unique_ptr<PointMuscle>> addModelMuscles(bodies::RigidSystem& rs, const core::ModelSpec& spec,
                                                          const ExternalEnd& external = {});

}  // namespace orosim::muscles
