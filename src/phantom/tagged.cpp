#include "src/phantom/tagged.h"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "src/core/error.h"
#include "src/core/log.h"
#include "src/core/nifti.h"
#include "src/core/surface_ops.h"
#include "src/motion/demons.h"
#include "src/motion/displacement_field.h"
#include "src/motion/field_inversion.h"
#include "src/motion/spamm.h"
#include "src/phantom/sampling.h"

namespace orosim::phantom {

namespace fs = std::filesystem;
using core::Vec3;

namespace {

// The TF1 reference grid: material points of the voxels inside the tongue, and the order in
// which the outside voxels are filled (breadth first from the tissue).
struct ReferenceGrid {
  core::Image grid;  // 3 components (a displacement field's grid)
  std::vector<std::optional<core::MaterialPoint>> material;
  std::vector<std::size_t> fillOrder;  // outside voxels, nearest the tissue first
};

ReferenceGrid referenceGrid(const core::VolumeMesh& tf1, double spacing, double margin) {
  ReferenceGrid r;
  Eigen::AlignedBox3d box = core::boundingBox(tf1.nodes);
  box.extend(box.min() - Vec3::Constant(margin));
  box.extend(box.max() + Vec3::Constant(margin));
  r.grid = makeGrid(box, Vec3::Constant(spacing), 3);
  r.material = voxelMaterialPoints(tf1, r.grid);
  const auto& d = r.grid.dims;
  std::vector<char> seen(r.material.size(), 0);
  std::vector<std::size_t> front;
  for (std::size_t v = 0; v < r.material.size(); ++v)
    if (r.material[v]) seen[v] = 1, front.push_back(v);
  if (front.empty()) throw InputError("tagged slices: no voxel of the reference grid lies in the tongue");
  while (!front.empty()) {
    std::vector<std::size_t> next;
    for (std::size_t v : front) {
      const int i = int(v % d[0]), j = int((v / d[0]) % d[1]), k = int(v / (std::size_t(d[0]) * d[1]));
      const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
      for (const auto& n : nb) {
        if (n[0] < 0 || n[1] < 0 || n[2] < 0 || n[0] >= d[0] || n[1] >= d[1] || n[2] >= d[2]) continue;
        const std::size_t w = r.grid.index(n[0], n[1], n[2]);
        if (seen[w]) continue;
        seen[w] = 1;
        next.push_back(w);
        r.fillOrder.push_back(w);
      }
    }
    front.swap(next);
  }
  return r;
}

// u(X) = x_f(X) - X inside the tongue, extended outside: each outside voxel (nearest first)
// takes the mean of its filled neighbours, then a few smoothing sweeps over the outside.
motion::DisplacementField lagrangianField(const ReferenceGrid& r, const core::VolumeMesh& tf1,
                                          const std::vector<Vec3>& nodes) {
  core::Image u = r.grid;
  const std::size_t n = u.numVoxels();
  std::vector<char> filled(n, 0);
  const auto& d = u.dims;
  for (std::size_t v = 0; v < n; ++v) {
    if (!r.material[v]) continue;
    const Vec3 disp = materialPosition(tf1, nodes, *r.material[v]) - materialPosition(tf1, tf1.nodes, *r.material[v]);
    for (int c = 0; c < 3; ++c) u.data[c * n + v] = float(disp[c]);
    filled[v] = 1;
  }
  auto neighbourMean = [&](std::size_t v, bool onlyFilled) {
    const int i = int(v % d[0]), j = int((v / d[0]) % d[1]), k = int(v / (std::size_t(d[0]) * d[1]));
    const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
    Vec3 s = Vec3::Zero();
    int m = 0;
    for (const auto& q : nb) {
      if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= d[0] || q[1] >= d[1] || q[2] >= d[2]) continue;
      const std::size_t w = u.index(q[0], q[1], q[2]);
      if (onlyFilled && !filled[w]) continue;
      s += Vec3(u.data[w], u.data[n + w], u.data[2 * n + w]);
      ++m;
    }
    return m ? Vec3(s / m) : Vec3::Zero();
  };
  for (std::size_t v : r.fillOrder) {
    const Vec3 m = neighbourMean(v, true);
    for (int c = 0; c < 3; ++c) u.data[c * n + v] = float(m[c]);
    filled[v] = 1;
  }
  for (int sweep = 0; sweep < 10; ++sweep)
    for (std::size_t v : r.fillOrder) {
      const Vec3 m = neighbourMean(v, false);
      for (int c = 0; c < 3; ++c) u.data[c * n + v] = float(m[c]);
    }
  return motion::DisplacementField(std::move(u), "truth u(1->f)");
}

// v(x) = X(x) - x on a grid over the frame's current tongue.
motion::DisplacementField inverseField(const motion::DisplacementField& u, const std::vector<Vec3>& nodes, double spacing,
                                       double margin) {
  Eigen::AlignedBox3d box = core::boundingBox(nodes);
  box.extend(box.min() - Vec3::Constant(margin));
  box.extend(box.max() + Vec3::Constant(margin));
  core::Image g = makeGrid(box, Vec3::Constant(spacing), 3);
  const std::size_t n = g.numVoxels();
  motion::InversionOptions io;
  io.maxFixedPointIterations = 40;
  for (int k = 0; k < g.dims[2]; ++k)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i) {
        const motion::PointInversion p = motion::invertAtPoint(u, g.worldOf(i, j, k), io);
        const std::size_t v = g.index(i, j, k);
        for (int c = 0; c < 3; ++c) g.data[c * n + v] = float(p.v[c]);
      }
  return motion::DisplacementField(std::move(g), "truth v(f->1)");
}

motion::SliceOrientation orientationOf(int a) {
  return a == 0 ? motion::SliceOrientation::Coronal : a == 1 ? motion::SliceOrientation::Sagittal : motion::SliceOrientation::Axial;
}

}  // namespace

core::TaggedSeries writeTaggedSlices(const core::VolumeMesh& mesh, const std::vector<std::vector<Vec3>>& frames,
                                     const std::vector<double>& times, const std::vector<int>& tfFrames,
                                     const TaggedOptions& o, const std::string& datasetDir, TaggedReport* report) {
  const auto start = std::chrono::steady_clock::now();
  if (frames.size() < 2 || frames.size() != times.size()) throw InputError("tagged slices: need >= 2 frames with one time each");
  if (!(o.tagSpacing > 2 * o.pixelSpacing)) throw InputError("tagged slices: the tag spacing must exceed two pixels (Nyquist)");
  if (o.slicesPerOrientation < 1 || !(o.mapSpacing > 0) || !(o.thickness > 0) || !(o.noiseSigma >= 0))
    throw InputError("tagged slices: slices per orientation >= 1, positive map spacing and thickness, noise >= 0");
  core::VolumeMesh tf1 = mesh;
  tf1.nodes = frames[0];
  fs::create_directories(fs::path(datasetDir) / "tagged");
  const ReferenceGrid ref = referenceGrid(tf1, o.mapSpacing, 4.0);
  // Density: 1 at the voxels inside the TF1 tongue, smoothed over about a voxel (a soft edge;
  // no partial-volume sampling needed for tags).
  core::Image density = ref.grid;
  density.ncomp = 1;
  density.data.assign(density.numVoxels(), 0.0f);
  for (std::size_t v = 0; v < ref.material.size(); ++v) density.data[v] = ref.material[v] ? 1.0f : 0.0f;
  motion::gaussianSmooth(density, 0.6);
  const motion::ScalarField tissue = motion::scalarFieldFromImage(density);

  // Slice geometry: stacks through the TF1 tongue, the field of view over every frame.
  const Eigen::AlignedBox3d box0 = core::boundingBox(frames[0]);
  Eigen::AlignedBox3d all = box0;
  for (const auto& f : frames) all.extend(core::boundingBox(f));
  all.extend(all.min() - Vec3::Constant(o.margin));
  all.extend(all.max() + Vec3::Constant(o.margin));
  struct Planned {
    motion::SliceGeometry g;
    core::TaggedSlice desc;
    core::Image image[2];
  };
  std::vector<Planned> slices;
  for (int a : {1, 0, 2}) {  // sagittal (normal y), coronal (x), axial (z)
    const motion::SliceOrientation orient = orientationOf(a);
    const Eigen::Matrix3d axes = motion::sliceAxes(orient);
    int ua = 0, va = 0;
    axes.col(0).cwiseAbs().maxCoeff(&ua);
    axes.col(1).cwiseAbs().maxCoeff(&va);
    for (int s = 0; s < o.slicesPerOrientation; ++s) {
      Planned p;
      p.g.orientation = orient;
      const double f = o.slicesPerOrientation == 1 ? 0.5 : 0.25 + 0.5 * s / (o.slicesPerOrientation - 1);
      p.g.position = box0.min()[a] + f * box0.sizes()[a];
      p.g.origin = Eigen::Vector2d(all.min()[ua], all.min()[va]);
      p.g.width = int(std::ceil(all.sizes()[ua] / o.pixelSpacing)) + 1;
      p.g.height = int(std::ceil(all.sizes()[va] / o.pixelSpacing)) + 1;
      p.g.pixelSpacing = o.pixelSpacing;
      p.g.thickness = o.thickness;
      p.desc.name = std::string(motion::orientationName(orient)) + "_" + std::to_string(s + 1);
      p.desc.orientation = motion::orientationName(orient);
      for (int t = 0; t < 2; ++t) {
        core::TaggedDirection d;
        d.direction = axes.col(t);
        d.spacing = o.tagSpacing;
        d.file = (fs::path(datasetDir) / "tagged" / (p.desc.name + (t == 0 ? "_u" : "_v") + ".nii.gz")).string();
        p.desc.tags.push_back(d);
      }
      slices.push_back(std::move(p));
    }
  }
  motion::SpammOptions so;
  so.t1 = o.t1;
  so.noiseSigma = o.noiseSigma;
  so.tissue = tissue;
  so.throughPlaneSamples = o.throughPlaneSamples;
  const int nf = int(frames.size());
  for (int f = 0; f < nf; ++f) {
    const motion::DisplacementField u = lagrangianField(ref, tf1, frames[f]);
    const motion::DisplacementField v = inverseField(u, frames[f], o.mapSpacing, o.margin);
    const motion::ReferenceMap map = [&v](const Eigen::Vector3d& x) -> Eigen::Vector3d { return x + v(x); };
    so.time = times[f];
    for (std::size_t s = 0; s < slices.size(); ++s)
      for (int t = 0; t < 2; ++t) {
        motion::TagSpec tag;
        tag.direction = slices[s].desc.tags[t].direction;
        tag.spacing = o.tagSpacing;
        so.tags = {tag};
        so.seed = o.seed * 1000003u + std::uint64_t(f) * 7919u + std::uint64_t(s) * 31u + std::uint64_t(t);
        const core::Image im = motion::spammSlice(slices[s].g, map, so);
        core::Image& acc = slices[s].image[t];
        if (f == 0) {
          acc = im;
          acc.ncomp = nf;
          acc.data.assign(im.numVoxels() * nf, 0.0f);
          acc.description = slices[s].desc.name + " tags " + (t == 0 ? "u" : "v") + ", frames as components";
        }
        for (std::size_t p = 0; p < im.numVoxels(); ++p) acc.data[f * im.numVoxels() + p] = float(std::lround(kTaggedCounts * im.data[p]));
      }
    if (f % 8 == 0) core::logInfo() << "tagged slices: frame " << f + 1 << "/" << nf;
  }
  core::TaggedSeries out;
  out.times = times;
  out.tfFrames = tfFrames;
  out.flipAngles = so.flipAngles;
  out.t1 = o.t1;
  out.noiseSigma = o.noiseSigma;
  for (Planned& p : slices) {
    for (int t = 0; t < 2; ++t) core::writeNifti(p.desc.tags[t].file, p.image[t], core::NiftiDatatype::Int16);
    out.slices.push_back(p.desc);
  }
  out.path = (fs::path(datasetDir) / "tagged" / "tagged.json").string();
  core::writeTaggedSeries(out, out.path, datasetDir);
  if (report) {
    report->frames = nf;
    report->slices = int(slices.size());
    report->images = nf * int(slices.size()) * 2;
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return out;
}

}  // namespace orosim::phantom
