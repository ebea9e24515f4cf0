#include "src/phantom/speaker_extras.h"

#include <cmath>
#include <filesystem>

#include "src/core/dataset_jaw.h"
#include "src/core/log.h"
#include "src/core/nifti.h"
#include "src/core/surface_ops.h"
#include "src/motion/control_points.h"
#include "src/phantom/sampling.h"

namespace orosim::phantom {

namespace fs = std::filesystem;
using core::Vec3;

namespace {
std::string numbered(const std::string& stem, int n, const std::string& ext) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%02d%s", stem.c_str(), n, ext.c_str());
  return buf;
}
}  // namespace

void writeSpeakerExtras(const PhantomOptions& o, const core::VolumeMesh& mesh, const std::vector<std::vector<Vec3>>& frames,
                        const std::vector<std::vector<Vec3>>& taggedFrames, const std::vector<double>& taggedTimes,
                        const std::vector<int>& tfTagged, const std::vector<Eigen::Isometry3d>& mandible,
                        const core::TriMesh& mandibleMm, core::StagedDirectory& out, core::SpeakerDataset& d, PhantomReport& rep) {
  const int nTf = static_cast<int>(frames.size());
  // Isotropic super-resolution cine: the same contrast and noise as the sparse cine.
  if (o.cine && o.cineIsotropic) {
    fs::create_directories(out.file("cine"));
    Eigen::AlignedBox3d box = core::boundingBox(frames[0]);
    for (const auto& f : frames) box.extend(core::boundingBox(f));
    box.extend(box.min() - Vec3::Constant(10));
    box.extend(box.max() + Vec3::Constant(10));
    const core::Image grid = makeGrid(box, Vec3::Constant(o.cineIsotropicSpacing), 1);
    std::mt19937 rng(o.seed * 7u + 3u);
    for (int tf = 1; tf <= nTf; ++tf) {
      core::Image img = occupancy(mesh, frames[tf - 1], grid, 2);
      cineIntensities(img, o.cineNoise, rng);
      img.description = "cine TF " + std::to_string(tf) + " isotropic";
      const std::string path = out.file("cine/" + numbered("iso", tf, ".nii.gz"));
      core::writeNifti(path, img, core::NiftiDatatype::Int16);
      d.cineIsotropic.push_back(path);
    }
  }
  // SPAMM-tagged slices from the true deformation.
  if (o.tagged.enabled) {
    TaggedOptions to = o.tagged;
    to.seed = o.seed;
    const core::TaggedSeries s = writeTaggedSlices(mesh, taggedFrames, taggedTimes, tfTagged, to, out.path(), &rep.tagged);
    d.tagged = s.path;
    core::logInfo() << "phantom " << o.name << ": " << rep.tagged.images << " tagged images (" << rep.tagged.slices << " slices x 2 tag "
                    << "directions x " << rep.tagged.frames << " frames) in " << rep.tagged.seconds << " s";
  }
  // Lower-lip/chin points: surface points of the chin moving with the mandible, with noise.
  if (o.jawPointCount > 0 && !mandible.empty()) {
    motion::JawControlPointOptions jo;
    jo.count = o.jawPointCount;
    jo.prefix = "chin";
    const std::vector<motion::ControlPoint> pts = motion::selectJawControlPoints(mandibleMm, jo, "phantom mandible");
    core::JawPoints jp;
    std::mt19937 rng(o.seed * 13u + 5u);
    std::normal_distribution<double> noise(0, o.jawNoise);
    for (const auto& p : pts) jp.names.push_back(p.name);
    for (int tf = 1; tf <= nTf; ++tf) {
      jp.times.push_back(o.utterance.frameTime(tf));
      std::vector<Vec3> row;
      for (const auto& p : pts) {
        Vec3 x = mandible[tf - 1] * p.position;
        if (o.jawNoise > 0) x += Vec3(noise(rng), noise(rng), noise(rng));
        row.push_back(x);
      }
      jp.positions.push_back(row);
    }
    const std::string path = out.file("motion/jaw_points.csv");
    core::writeJawPoints(path, jp, {"lower-lip and chin points tracked at each TF (they move with the mandible)"});
    d.jawPoints = path;
  }
}

}  // namespace orosim::phantom
