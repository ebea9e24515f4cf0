#include "src/phantom/phantom.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "muscles/exciters.h"
#include "src/core/atomic_file.h"
#include "src/core/csv.h"
#include "src/core/dataset.h"
#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/io_vtk.h"
#include "src/core/log.h"
#include "src/core/model_loader.h"
#include "src/core/nifti.h"
#include "src/core/surface_ops.h"
#include "src/model/coupled_model.h"
#include "src/phantom/sampling.h"
#include "src/phantom/speaker_extras.h"
#include "src/template/generator.h"

namespace orosim::phantom {

namespace fs = std::filesystem;
using core::Vec3;

PhantomOptions phantomPreset(const std::string& name) {
  PhantomOptions o;
  o.name = "speaker-" + name;
  tmpl::TemplateParams& p = o.anatomy;
  if (name == "a") {
    p.scale = 0.97;
    p.tongueLength = 1.05;
    p.tongueWidth = 48;
    p.palateHeight = 0.92;
    o.seed = 11;
    o.tagged.subframes = 2;
  } else if (name == "b") {
    p.scale = 1.04;
    p.tongueLength = 0.95;
    p.tongueHeight = 1.06;
    p.palateHeight = 1.1;
    p.jawWidth = 1.05;
    p.airwayLength = 1.06;
    o.seed = 22;
    o.tagged.subframes = 2;
  } else if (name == "mini") {
    p.tongueElementsLong = 8;  // every bundle keeps at least one element
    p.tongueElementsRadial = 4;
    p.tongueElementsWide = 6;
    p.boneGrid = 5;
    p.tongueLength = 1.03;
    p.palateHeight = 0.95;
    o.utterance = compressUtterance(agisUtterance(), 9, 0.03);
    o.settleTime = 0.06;
    o.truthStep = 0.0075;  // 4 steps a TF
    o.motionSpacing = 2.5;
    o.seed = 5;
    o.tagged.subframes = 4;  // 9 TFs are too coarse for HARP: tagged frames at every truth step
  } else {
    throw InputError("phantom: unknown preset '" + name + "' (expected a, b or mini)");
  }
  p.name = o.name;
  return o;
}

namespace {

void validateOptions(const PhantomOptions& o) {
  validateUtterance(o.utterance);
  const Effects& e = o.effects;
  model::gravityForPosture(e.gravity, Vec3(0, 0, -9.81));  // throws for an unknown posture
  if (!(std::abs(e.asymmetry) < 1)) throw InputError("phantom: asymmetry must lie in (-1, 1)");
  if (!(e.stiffnessScale > 0)) throw InputError("phantom: stiffness scale must be positive");
  validateAirwayNarrowing(e.airwayNarrowing);
  if (o.truthRefine < 0 || o.truthRefine > 2) throw InputError("phantom: truth refinement must be 0, 1 or 2");
  if (!(o.truthStep > 0) || !(o.motionSpacing > 0) || !(o.motionNoise >= 0) || !(o.surfaceNoise >= 0) || !(o.settleTime >= 0))
    throw InputError("phantom: step, spacing and noise levels must be positive (noise may be 0)");
}

// The truth model: the speaker's template, refined, with the effects that live in the model.
tmpl::Template truthTemplate(const PhantomOptions& o, const SmoothWarp& warp) {
  tmpl::TemplateParams p = o.anatomy;
  p.refine += o.truthRefine;
  tmpl::Template t = tmpl::generateTemplate(p);
  warpTemplate(t, warp);
  if (o.effects.stiffnessScale != 1)
    for (const char* k : {"C10", "C01", "C20", "bulk_modulus"}) {
      auto& params = t.model.components.at(0).material.params;
      if (params.count(k)) params[k] *= o.effects.stiffnessScale;
    }
  if (o.effects.asymmetry != 0) t.model = muscles::ExciterSet::splitBilateral(t.model);
  return t;
}

std::vector<Vec3> nodesMm(const fem::Vector& x) {
  std::vector<Vec3> out(x.size() / 3);
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = x.segment<3>(3 * k) * 1e3;
  return out;
}

core::TriMesh toMm(core::TriMesh m) {
  m.scale(1e3);
  return m;
}

std::string tfName(const std::string& stem, int tf, const std::string& ext) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%02d%s", stem.c_str(), tf, ext.c_str());
  return buf;
}

}  // namespace

PhantomReport makePhantom(const PhantomOptions& o, const std::string& dir) {
  validateOptions(o);
  const auto start = std::chrono::steady_clock::now();
  core::StagedDirectory out(dir, "manifest.json", "phantom");
  fs::create_directories(out.file("truth"));
  fs::create_directories(out.file("surfaces"));
  fs::create_directories(out.file("motion"));
  // The speaker's anatomy: the template's parameters plus a smooth random warp, the same for
  // the truth (refined) and for truth/speaker_model (the speaker's resolution: what an exact
  // registration would give the pipeline).
  tmpl::Template speaker = tmpl::generateTemplate(o.anatomy);
  const SmoothWarp warp(templateBoxMm(speaker), o.warp, o.seed);
  warpTemplate(speaker, warp);
  tmpl::writeTemplate(speaker, out.file("truth/speaker_model"));
  const tmpl::Template t = truthTemplate(o, warp);
  const std::string modelDir = out.file("truth/model");
  tmpl::writeTemplate(t, modelDir);
  const core::LoadedModel L = core::loadModel((fs::path(modelDir) / "model.json").string());

  model::CoupledOptions co;
  co.contact = o.effects.contact;
  co.gravity = model::gravityForPosture(o.effects.gravity, L.spec.gravity);
  model::CoupledModel m(L, co);
  m.initialize();
  const Vec3 g = co.gravity ? *co.gravity : L.spec.gravity;

  // Activations of the truth model's exciters from the utterance (split exciters E_L, E_R
  // take E's level scaled by 1 +- asymmetry).
  std::vector<std::string> names;
  for (const auto& e : m.exciters().exciters()) names.push_back(e.name);
  auto activationsAt = [&](double time) { return sidedActivations(o.utterance, names, o.effects.asymmetry, time); };

  PhantomReport rep;
  rep.warpMaxDisplacement = warp.maxDisplacement();
  rep.warpMaxGradient = warp.maxGradientNorm();
  const std::vector<double> rest(names.size(), 0.0);
  const bool hasMandible = L.spec.body("mandible") && !L.spec.body("mandible")->fixed;
  const double period = o.utterance.framePeriod;
  const int perFrame = std::max(1, static_cast<int>(std::lround(period / o.truthStep)));
  const double h = period / perFrame;
  if (o.tagged.enabled && (o.tagged.subframes < 1 || perFrame % o.tagged.subframes != 0))
    throw InputError("phantom: tagged sub-frames (" + std::to_string(o.tagged.subframes) + ") must divide the truth's " +
                     std::to_string(perFrame) + " steps per TF");
  const int stepsPerTagged = o.tagged.enabled ? perFrame / o.tagged.subframes : perFrame;
  if (g.norm() > 0 && o.settleTime > 0) {
    const int n = static_cast<int>(std::ceil(o.settleTime / h));
    for (int i = 0; i < n; ++i, ++rep.steps) m.step(h, rest);
  }
  const double t0 = m.time();
  const core::VolumeMesh& mesh = L.components.at(m.tongueName());
  std::vector<std::vector<Vec3>> frames;       // tongue nodes per TF, mm
  std::vector<std::vector<Vec3>> taggedFrames;  // tongue nodes per tagged frame, mm
  std::vector<double> taggedTimes;
  std::vector<int> tfTagged;
  std::vector<Eigen::Isometry3d> mandible;     // mandible motion from its rest pose per TF, mm
  std::vector<std::vector<double>> acts, bodies;
  auto recordTagged = [&]() {
    taggedFrames.push_back(nodesMm(m.solver().positions()));
    taggedTimes.push_back(m.time() - t0);
  };
  auto record = [&]() {
    frames.push_back(nodesMm(m.solver().positions()));
    tfTagged.push_back(static_cast<int>(taggedFrames.size()) - 1);
    // A body's frame is at its centre of mass with the world's axes at rest (bodies/), so the
    // motion from rest is pose * rest^-1. (Calling bodyPose before the first step broke the
    // coupling's first step here: poses are read only after steps.)
    SimTK::Transform X;
    if (hasMandible) {
      const Vec3 com = L.spec.body("mandible")->com;
      X = m.bodyPose("mandible") * ~SimTK::Transform(SimTK::Vec3(com[0], com[1], com[2]));
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T.linear()(r, c) = X.R()[r][c];
      T.translation()[r] = X.p()[r] * 1e3;
    }
    mandible.push_back(T);
    std::vector<double> a{m.time() - t0};
    for (double v : m.activations()) a.push_back(v);
    acts.push_back(a);
    std::vector<double> b{m.time() - t0};
    for (const core::BodySpec& bs : L.spec.bodies) {
      if (bs.fixed) continue;
      const SimTK::Transform X = m.bodyPose(bs.name);
      const SimTK::Vec3 ang = X.R().convertRotationToBodyFixedXYZ();
      for (int c = 0; c < 3; ++c) b.push_back(X.p()[c] * 1e3);
      for (int c = 0; c < 3; ++c) b.push_back(ang[c]);
    }
    bodies.push_back(b);
  };
  recordTagged();
  record();
  for (int tf = 2; tf <= o.utterance.frames; ++tf) {
    for (int i = 1; i <= perFrame; ++i, ++rep.steps) {
      const double tEnd = m.time() - t0 + h;
      m.step(h, activationsAt(tEnd));
      if (i % stepsPerTagged == 0) recordTagged();
    }
    record();
    core::logInfo() << "phantom " << o.name << ": TF " << tf << "/" << o.utterance.frames;
  }
  rep.truthNodes = static_cast<int>(mesh.nodes.size());
  rep.truthElements = static_cast<int>(mesh.cells.size());
  for (const auto& f : frames)
    for (std::size_t k = 0; k < f.size(); ++k) rep.maxDisplacement = std::max(rep.maxDisplacement, (f[k] - frames[0][k]).norm());

  std::mt19937 rng(o.seed);
  core::SpeakerDataset d;
  d.name = o.name;
  d.utterance = o.utterance.text;
  for (int tf = 1; tf <= o.utterance.frames; ++tf) d.times.push_back(o.utterance.frameTime(tf));
  for (const PhonemeTarget& p : o.utterance.phonemes) d.keyFrames[p.symbol] = p.keyFrame;

  // TF1 surfaces (the settled posture), mm.
  core::VolumeMesh tf1 = mesh;
  tf1.nodes = frames[0];
  auto surface = [&](const std::string& c, const core::TriMesh& s) {
    const std::string path = out.file("surfaces/" + c + ".ply");
    core::SurfaceWriteOptions w;
    w.unit = "mm";
    core::writeSurface(path, s, w);
    d.surfaces[c] = path;
  };
  surface("tongue", noisySurface(tf1.boundarySurface(), o.surfaceNoise, rng));
  surface("palate", toMm(t.surfaces.at("palate")));
  // surfaces/airway.ply: the TF 1 segmentation of the cine airway, written with the airway truth.
  surface("mandible", partialSurface(toMm(t.surfaces.at("mandible")), Vec3(-0.4, 0, 1), o.boneMissing, o.boneOutliers, o.boneNoise, rng));
  surface("hyoid", partialSurface(toMm(t.surfaces.at("hyoid")), Vec3(-1, 0, 0.2), o.boneMissing, o.boneOutliers, o.boneNoise, rng));
  d.partialSurfaces = {"mandible", "hyoid"};

  // Tagged-MRI motion: T(1->n) on a grid over the TF1 tongue, zero outside it.
  Eigen::AlignedBox3d box = core::boundingBox(frames[0]);
  box.extend(box.min() - Vec3::Constant(o.motionMargin));
  box.extend(box.max() + Vec3::Constant(o.motionMargin));
  core::Image grid = makeGrid(box, Vec3::Constant(o.motionSpacing), 3);
  const std::vector<std::optional<core::MaterialPoint>> mp = voxelMaterialPoints(tf1, grid);
  core::Image mask = makeGrid(box, Vec3::Constant(o.motionSpacing), 1);
  for (std::size_t v = 0; v < mp.size(); ++v) mask.data[v] = mp[v] ? 1.0f : 0.0f;
  mask.description = "tongue at TF1";
  core::writeNifti(out.file("motion/mask.nii.gz"), mask, core::NiftiDatatype::Int16);
  d.motionMask = out.file("motion/mask.nii.gz");
  d.motionNoise = o.motionNoise;
  std::normal_distribution<double> noise(0, o.motionNoise);
  for (int tf = 1; tf <= o.utterance.frames; ++tf) {
    core::Image u = grid;
    u.intentCode = 1007;  // NIFTI_INTENT_VECTOR
    u.description = "T(1->" + std::to_string(tf) + ") mm";
    const std::vector<Vec3>& x = frames[tf - 1];
    for (int k = 0; k < grid.dims[2]; ++k)
      for (int j = 0; j < grid.dims[1]; ++j)
        for (int i = 0; i < grid.dims[0]; ++i) {
          const auto& p = mp[grid.index(i, j, k)];
          if (!p) continue;
          const Vec3 disp = materialPosition(tf1, x, *p) - materialPosition(tf1, frames[0], *p);
          for (int c = 0; c < 3; ++c) u.at(i, j, k, c) = static_cast<float>(disp[c] + (o.motionNoise > 0 ? noise(rng) : 0.0));
        }
    const std::string path = out.file("motion/" + tfName("T", tf, ".nii.gz"));
    core::writeNifti(path, u, core::NiftiDatatype::Int16, kFieldStepMm);
    d.motionFields.push_back(path);
  }

  // Cine volumes: tongue against background with partial-volume edges and Rician noise. A
  // compact dataset keeps only the isotropic super-resolution volumes (what the tagged
  // pipeline reads) when there are any.
  if (o.cine && !(o.compact && o.cineIsotropic)) {
    fs::create_directories(out.file("cine"));
    Eigen::AlignedBox3d cbox = core::boundingBox(frames[0]);
    for (const auto& f : frames) cbox.extend(core::boundingBox(f));
    cbox.extend(cbox.min() - Vec3::Constant(10));
    cbox.extend(cbox.max() + Vec3::Constant(10));
    const core::Image cgrid = makeGrid(cbox, o.cineSpacing, 1);
    for (int tf = 1; tf <= o.utterance.frames; ++tf) {
      core::Image img = occupancy(mesh, frames[tf - 1], cgrid, 2);
      cineIntensities(img, o.cineNoise, rng);
      img.description = "cine TF " + std::to_string(tf);
      const std::string path = out.file("cine/" + tfName("tf", tf, ".nii.gz"));
      core::writeNifti(path, img, core::NiftiDatatype::Int16);
      d.cineVolumes.push_back(path);
    }
  }

  writeSpeakerExtras(o, mesh, frames, taggedFrames, taggedTimes, tfTagged, mandible, toMm(t.surfaces.at("mandible")), out, d, rep);

  // The cine airway at every TF and its area functions (airway_truth.h), dataset and truth.
  AirwayTruthRun airwayRun{t, mesh, frames, o.utterance, o.effects.airwayNarrowing, o.surfaceNoise, o.seed};
  if (o.compact) airwayRun.segmentationSpacing = o.cineIsotropicSpacing;
  const nlohmann::json airwayTruth = writeAirwayTruth(airwayRun, out, d);

  // The truth.
  std::vector<core::PvdEntry> series;
  for (int tf = 1; tf <= o.utterance.frames; ++tf) {
    core::VolumeMesh f = mesh;
    f.nodes = frames[tf - 1];
    const std::string file = tfName("tongue", tf, ".vtu");
    core::writeVtu(out.file("truth/" + file), f, "mm");
    series.push_back({o.utterance.frameTime(tf), file});
  }
  core::writePvd(out.file("truth/tongue.pvd"), series);
  core::CsvTable at;
  at.comments = {"ground-truth exciter activations at each TF (time from TF 1)"};
  at.columns = {"time_s"};
  at.columns.insert(at.columns.end(), names.begin(), names.end());
  at.rows = acts;
  core::writeCsv(out.file("truth/activations.csv"), at);
  core::CsvTable bt;
  bt.comments = {"body poses at each TF: frame origin (mm; at rest the centre of mass) and body-fixed XYZ angles (rad) from the rest "
                 "orientation (the world's axes)",
                 "unit: mm"};
  bt.columns = {"time_s"};
  for (const core::BodySpec& bs : L.spec.bodies)
    if (!bs.fixed)
      for (const char* c : {"_x", "_y", "_z", "_rx", "_ry", "_rz"}) bt.columns.push_back(bs.name + c);
  bt.rows = bodies;
  core::writeCsv(out.file("truth/bodies.csv"), bt);
  nlohmann::json j;
  j["name"] = o.name;
  j["seed"] = o.seed;
  j["template_params"] = nlohmann::json::parse(tmpl::templateParamsToJson(o.anatomy));
  j["truth_refine"] = o.truthRefine;
  j["truth_step_s"] = h;
  j["settle_time_s"] = t0;
  j["effects"] = {{"contact", o.effects.contact}, {"gravity", o.effects.gravity}, {"gravity_vector", {g[0], g[1], g[2]}},
                  {"asymmetry", o.effects.asymmetry}, {"stiffness_scale", o.effects.stiffnessScale}};
  j["noise"] = {{"motion_mm", o.motionNoise}, {"surface_mm", o.surfaceNoise}, {"bone_mm", o.boneNoise},
                {"bone_missing", o.boneMissing}, {"bone_outliers", o.boneOutliers}, {"cine_sigma", o.cineNoise}};
  j["truth_mesh"] = {{"nodes", rep.truthNodes}, {"elements", rep.truthElements}};
  j["max_displacement_mm"] = rep.maxDisplacement;
  j["effects"]["airway_narrowing"] = airwayTruth.at("narrowing");
  j["airway"] = airwayTruth;
  j["warp"] = {{"amplitude_mm", o.warp.amplitude}, {"width_mm", o.warp.width}, {"bumps", o.warp.bumps},
               {"max_displacement_mm", rep.warpMaxDisplacement}, {"max_gradient", rep.warpMaxGradient}};
  j["speaker_model"] = "truth/speaker_model/model.json";
  if (o.tagged.enabled)
    j["tagged"] = {{"frames", rep.tagged.frames}, {"subframes_per_tf", o.tagged.subframes}, {"slices", rep.tagged.slices},
                   {"noise_sigma", o.tagged.noiseSigma}, {"seconds", rep.tagged.seconds}};
  j["jaw_points"] = {{"count", o.jawPointCount}, {"noise_mm", o.jawNoise}};
  if (o.compact) {
    // Everything big that the pipeline never reads goes (the area functions stay).
    for (const std::string& p : d.airwaySurfaces) fs::remove(p);
    d.airwaySurfaces.clear();
    for (const char* sub : {"truth/model", "truth/speaker_model"}) fs::remove_all(out.file(sub));
    for (const auto& e : fs::directory_iterator(out.file("truth"))) {
      const std::string f = e.path().filename().string();
      if (f.rfind("tongue_", 0) == 0 || (f.rfind("airway_", 0) == 0 && e.path().extension() == ".ply") || f == "tongue.pvd")
        fs::remove(e.path());
    }
    j["speaker_model"] = nullptr;
    j["compact"] = "per-TF truth meshes, truth models and per-TF airway surfaces left out (orosim phantom --compact)";
  }
  core::writeFileAtomic(out.file("truth/phantom.json"), j.dump(2) + "\n");
  // The manifest last: a directory with a manifest is complete.
  writeDatasetManifest(d, out.path());
  out.commit();
  rep.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return rep;
}

}  // namespace orosim::phantom
