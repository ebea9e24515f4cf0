#include "src/model/model_airway.h"

#include <string>

#include "src/airway/area_function.h"
#include "src/airway/default_skin.h"

namespace orosim::model {

ModelAirway::ModelAirway(const core::LoadedModel& L, const CoupledModel& m) : L_(L) {
  if (L.airway.faces.empty() || L.centreline.size() < 2) return;
  std::map<std::string, core::TriMesh> surfaces = L.surfaces;
  for (const auto& [bn, mesh] : L.bodySurfaces) surfaces[bn] = mesh;
  airway::AirwaySkinOptions so;
  for (const core::BodySpec& b : L.spec.bodies)
    if (!b.fixed) so.restPoses[b.name] = Eigen::Isometry3d(Eigen::Translation3d(b.com));
  skin_ = std::make_unique<airway::SkinMesh>(airway::makeAirwaySkin(L.airway, L.components.at(m.tongueName()), surfaces, so));
  tongueMaster_ = skin_->findMaster("tongue");
  double length = 0;
  for (std::size_t i = 1; i < L.centreline.size(); ++i) length += (L.centreline[i] - L.centreline[i - 1]).norm();
  sectionLengthMm_ = length / kPlanes * 1e3;
}

ModelAirway::~ModelAirway() = default;

std::vector<double> ModelAirway::update(const CoupledModel& m) {
  if (tongueMaster_ >= 0) skin_->setFeNodes(tongueMaster_, m.solver().positions());
  for (const core::BodySpec& b : L_.spec.bodies) {
    const int k = skin_->findMaster(b.name);
    if (b.fixed || k < 0) continue;
    const SimTK::Transform X = m.bodyPose(b.name);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      T.translation()[r] = X.p()[r];
      for (int c = 0; c < 3; ++c) T.linear()(r, c) = X.R()[r][c];
    }
    skin_->setFramePose(k, T);
  }
  skin_->update();
  std::vector<double> areas;
  for (const airway::CrossSection& c : airway::crossSections(skin_->surface(), L_.centreline, kPlanes))
    areas.push_back(c.area * 1e6);
  return areas;
}

const core::TriMesh& ModelAirway::surface() const { return skin_->surface(); }

core::CsvTable ModelAirway::table() const {
  core::CsvTable t;
  t.comments = {"order: lips-first", "section_length_mm: " + std::to_string(sectionLengthMm_),
                "unit: mm^2; the skinned airway cut at 20 planes along the rest centreline"};
  t.columns.push_back("time_s");
  for (int k = 1; k <= kPlanes; ++k) t.columns.push_back("area_" + std::to_string(k) + "_mm2");
  return t;
}

}  // namespace orosim::model
