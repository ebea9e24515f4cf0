#include "src/airway/default_skin.h"

#include "src/core/log.h"

namespace orosim::airway {

WeightOptions AirwaySkinOptions::defaultWeights() {
  WeightOptions w;
  w.function = WeightFunction::InverseDistance;
  w.power = 2;
  w.nearest = 2;
  w.cutoff = 0.010;
  w.minWeight = 1e-3;
  w.normalBias = 4;
  return w;
}

SkinMesh makeAirwaySkin(const core::TriMesh& airway, const core::VolumeMesh& tongue,
                        const std::map<std::string, core::TriMesh>& surfaces, const AirwaySkinOptions& o) {
  SkinMesh skin(airway);
  if (!tongue.cells.empty()) skin.addFeMaster("tongue", tongue, o.feRotation);
  for (const char* name : {"mandible", "hyoid"}) {
    auto it = surfaces.find(name);
    if (it == surfaces.end()) continue;
    auto pose = o.restPoses.find(name);
    skin.addFrameMaster(name, pose == o.restPoses.end() ? Eigen::Isometry3d::Identity() : pose->second, it->second);
  }
  for (const char* name : {"maxilla", "palate", "pharynx_wall"}) {
    auto it = surfaces.find(name);
    if (it != surfaces.end()) skin.addFixedMaster(name, it->second);
  }
  skin.setBlending(o.blending);
  skin.computeWeights(o.weights);
  if (core::logEnabled(core::LogLevel::Debug)) {
    std::vector<int> dominant(skin.numMasters(), 0);
    for (std::size_t v = 0; v < skin.numVertices(); ++v) {
      const auto& w = skin.vertexWeights(static_cast<int>(v));
      int best = 0;
      for (std::size_t i = 1; i < w.size(); ++i)
        if (w[i].weight > w[best].weight) best = static_cast<int>(i);
      ++dominant[w[best].master];
    }
    auto line = core::logDebug();
    line << "airway skin: " << skin.numVertices() << " vertices; led by";
    for (int m = 0; m < skin.numMasters(); ++m) line << " " << skin.masterName(m) << " " << dominant[m];
  }
  return skin;
}

}  // namespace orosim::airway
