// The skinned airway of a coupled model over a run: the airway surface follows the FE tongue
// nodes and the mandible and hyoid frames (src/airway/default_skin.h); its area function at
// 20 planes along the rest centreline, lips first. Used by `orosim simulate` and `orosim
// inverse`, so forward and inverse runs write the same area_function.csv.
#pragma once
#include <memory>
#include <vector>

#include "src/core/csv.h"
#include "src/core/model_loader.h"
#include "src/model/coupled_model.h"

namespace orosim::airway {
class SkinMesh;
}

namespace orosim::model {

class ModelAirway {
 public:
  static constexpr int kPlanes = 20;
  // Disabled (enabled() false) when the model has no airway surface or centreline.
  ModelAirway(const core::LoadedModel& L, const CoupledModel& m);
  ~ModelAirway();
  ModelAirway(const ModelAirway&) = delete;
  ModelAirway& operator=(const ModelAirway&) = delete;
  bool enabled() const { return skin_ != nullptr; }
  // Moves the skin to the model's current tongue nodes and body poses; returns the 20 areas
  // (mm^2, lips first). Requires enabled().
  std::vector<double> update(const CoupledModel& m);
  // The current skinned surface (m).
  const core::TriMesh& surface() const;
  // An empty area-function table in the acoustics format (docs/acoustics.md): time_s and
  // area_K_mm2, K = 1 (lips) .. 20, with the section length in the comments.
  core::CsvTable table() const;

 private:
  const core::LoadedModel& L_;
  std::unique_ptr<airway::SkinMesh> skin_;
  int tongueMaster_ = -1;
  double sectionLengthMm_ = 0;
};

}  // namespace orosim::model
