#include "src/motion/tagged_motion.h"

#include <chrono>
#include <cmath>

#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/log.h"
#include "src/core/nifti.h"

namespace orosim::motion {

TaggedFrameMotion::TaggedFrameMotion(std::shared_ptr<const IncompressibleFlowFit> flow, std::shared_ptr<const VectorSpline> linear)
    : flow_(std::move(flow)), linear_(std::move(linear)) {}

Vec3 TaggedFrameMotion::reference(const Vec3& x) const {
  if (flow_) return flow_->reference(x);
  if (linear_) return x - linear_->displacement(x);
  return x;
}

Mat3 TaggedFrameMotion::referenceGradient(const Vec3& x) const {
  if (flow_) return flow_->referenceGradient(x);
  if (linear_) return Mat3::Identity() - linear_->gradient(x);
  return Mat3::Identity();
}

double TaggedFrameMotion::divergence(const Vec3& x) const {
  if (flow_) return flow_->velocity().divergence(x);
  if (linear_) return linear_->divergence(x);
  return 0.0;
}

Vec3 TaggedFrameMotion::forward(const Vec3& p) const {
  if (identity()) return p;
  Vec3 x = p + (p - reference(p));
  for (int it = 0; it < 40; ++it) {
    const Vec3 r = reference(x) - p;
    if (r.norm() < 1e-7) return x;
    x -= referenceGradient(x).inverse() * r;
  }
  const Vec3 r = reference(x) - p;
  if (r.norm() < 1e-4) return x;
  throw NumericalError("tagged motion: the position of TF1 point (" + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " +
                       std::to_string(p[2]) + ") mm was not found (residual " + std::to_string(r.norm()) + " mm)");
}

namespace {

// The tracked mask without the pixels within r of its edge.
void erode(core::Image& tracked, int r) {
  if (r <= 0) return;
  const core::Image in = tracked;
  for (int j = 0; j < in.dims[1]; ++j)
    for (int i = 0; i < in.dims[0]; ++i) {
      if (!in.at(i, j, 0)) continue;
      bool keep = true;
      for (int b = -r; b <= r && keep; ++b)
        for (int a = -r; a <= r && keep; ++a) {
          const int x = i + a, y = j + b;
          keep = x >= 0 && y >= 0 && x < in.dims[0] && y < in.dims[1] && in.at(x, y, 0);
        }
      if (!keep) tracked.at(i, j, 0) = 0;
    }
}

std::vector<Vec3> vertexNormals(const core::TriMesh& s) {
  std::vector<Vec3> n(s.vertices.size(), Vec3::Zero());
  for (const auto& f : s.faces) {
    const Vec3 a = (s.vertices[f[1]] - s.vertices[f[0]]).cross(s.vertices[f[2]] - s.vertices[f[0]]);
    for (int v : f) n[v] += a;
  }
  for (Vec3& v : n)
    if (v.norm() > 0) v.normalize();
  return n;
}

}  // namespace

std::vector<DenseReference> harpSliceMotion(const core::TaggedSeries& series, const core::TaggedSlice& slice, const HarpOptions& o,
                                            bool sweep) {
  if (slice.tags.size() != 2) throw InputError(series.path + ": slice '" + slice.name + "' needs two tag directions");
  const core::Image a = core::readNifti(slice.tags[0].file), b = core::readNifti(slice.tags[1].file);
  std::vector<core::Image> first, second;
  const int last = series.tfFrames.back();
  for (int f = 0; f <= last; ++f) {
    first.push_back(core::taggedFrame(a, f));
    second.push_back(core::taggedFrame(b, f));
  }
  TagSpec ta, tb;
  ta.direction = slice.tags[0].direction;
  ta.spacing = slice.tags[0].spacing;
  tb.direction = slice.tags[1].direction;
  tb.spacing = slice.tags[1].spacing;
  const HarpSlice harp(first, second, ta, tb, o);
  std::vector<DenseReference> out(series.tfFrames.size());
  if (sweep) {
    out = harp.denseReferences(series.tfFrames);
    out[0] = DenseReference{};  // TF1 itself is the reference
  } else {
    for (std::size_t n = 1; n < series.tfFrames.size(); ++n) out[n] = harp.denseReference(series.tfFrames[n]);
  }
  return out;
}

TaggedMotion taggedMotion(const core::SpeakerDataset& d, const TaggedMotionOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (d.tagged.empty()) throw InputError(d.manifest + ": 'tagged': the dataset has no tagged slices (needed by --source tagged)");
  const std::vector<std::string>& cine = d.cineIsotropic.empty() ? d.cineVolumes : d.cineIsotropic;
  if (cine.empty()) throw InputError(d.manifest + ": 'cine': the tagged pipeline needs cine volumes for the surface motion");
  if (o.stride < 1 || o.surfacePoints < 0 || !(o.surfaceWeight > 0)) throw InputError("tagged motion: stride >= 1, surface points >= 0, weight > 0");
  const core::TaggedSeries series = core::readTaggedSeries(d.tagged, d.dir, d.numFrames());
  const int nTf = d.numFrames();
  TaggedMotion out;
  out.frames.resize(nTf);
  TaggedMotionReport& rep = out.report;
  rep.slices = int(series.slices.size());
  rep.taggedFrames = series.numFrames();
  rep.harpSamples.assign(nTf, 0);
  rep.harpRejected.assign(nTf, 0);
  rep.surfaceSamples.assign(nTf, 0);
  rep.flowIterations.assign(nTf, 0);
  rep.demonsError.assign(nTf, 0.0);
  // 1. HARP, slice by slice (each slice's dense references at every TF).
  std::vector<std::vector<DenseReference>> harp;
  for (const core::TaggedSlice& s : series.slices) {
    harp.push_back(harpSliceMotion(series, s, o.harp, o.harpSweep));
    for (DenseReference& r : harp.back()) erode(r.tracked, o.edgeErosion);
  }
  // 2. The TF1 surface and its normals, spread.
  const core::TriMesh surface = core::readSurface(d.surfaces.at("tongue"));
  const std::vector<Vec3> normals = vertexNormals(surface);
  std::vector<int> chosen;
  if (o.surfacePoints > 0) {
    std::vector<Vec3> cand;
    std::vector<int> ids;
    for (std::size_t v = 0; v < surface.vertices.size(); ++v)
      if (normals[v].norm() > 0) cand.push_back(surface.vertices[v]), ids.push_back(int(v));
    const int count = std::min<int>(o.surfacePoints, int(cand.size()));
    for (int k : farthestPointSample(cand, count, 0.0, d.surfaces.at("tongue"))) chosen.push_back(ids[k]);
  }
  const core::Image fixed = core::readNifti(cine[0]);
  std::unique_ptr<DisplacementField> velocity;
  double tagSpacing = 1e300;
  for (const core::TaggedSlice& sl : series.slices)
    for (const auto& t : sl.tags) tagSpacing = std::min(tagSpacing, t.spacing);
  for (int n = 2; n <= nTf; ++n) {
    std::vector<ProjectedSample> samples;
    if (!chosen.empty()) {
      const core::Image moving = core::readNifti(cine[n - 1]);
      const DemonsResult dr = logDomainDemons(fixed, moving, o.demons, velocity.get());
      velocity = std::make_unique<DisplacementField>(dr.velocity);
      rep.demonsError[n - 1] = dr.initialError > 0 ? dr.finalError / dr.initialError : 0.0;
      for (int v : chosen) {
        const Vec3 X = surface.vertices[v];
        const Vec3 s = dr.displacement(X);
        ProjectedSample p;
        p.position = X + s;
        p.direction = normals[v];
        p.value = normals[v].dot(s);
        p.weight = o.surfaceWeight;
        samples.push_back(p);
      }
      rep.surfaceSamples[n - 1] = int(chosen.size());
    }
    // HARP samples, optionally gated by the surface motion: a sample whose displacement
    // component differs from the surface-only field's (the demons samples alone, interpolated
    // divergence-free) by more than harpGate tag periods is taken to have jumped a tag (HARP
    // cannot tell by itself) and dropped. Only as good as that field (docs/motion.md).
    std::vector<ProjectedSample> tags;
    for (const auto& h : harp) addDenseReferenceSamples(tags, h[n - 1], o.stride);
    if (o.harpGate > 0 && !samples.empty() && !tags.empty()) {
      const VectorSpline prior(samples, o.flow.spline);
      const double gate = o.harpGate * tagSpacing;
      std::vector<ProjectedSample> kept;
      for (const ProjectedSample& p : tags)
        if (std::abs(p.direction.dot(prior.displacement(p.position)) - p.value) <= gate) kept.push_back(p);
      rep.harpRejected[n - 1] = int(tags.size() - kept.size());
      tags.swap(kept);
    }
    rep.harpSamples[n - 1] = int(tags.size());
    samples.insert(samples.end(), tags.begin(), tags.end());
    if (samples.empty()) throw InputError(d.tagged + ": no tracked tissue at TF " + std::to_string(n));
    if (o.linear) {
      out.frames[n - 1] = TaggedFrameMotion(nullptr, std::make_shared<VectorSpline>(samples, o.flow.spline));
    } else {
      try {
        auto flow = std::make_shared<IncompressibleFlowFit>(samples, o.flow);
        rep.flowIterations[n - 1] = flow->iterations();
        out.frames[n - 1] = TaggedFrameMotion(flow, nullptr);
      } catch (const NumericalError& e) {
        // Never silent: logged and reported (flow iterations -1), the linear fit used.
        core::logWarn() << "tagged motion: TF " << n << ": " << e.what() << "; using the linear divergence-free fit";
        rep.flowIterations[n - 1] = -1;
        out.frames[n - 1] = TaggedFrameMotion(nullptr, std::make_shared<VectorSpline>(samples, o.flow.spline));
      }
    }
    core::logInfo() << "tagged motion: TF " << n << "/" << nTf << ": " << rep.harpSamples[n - 1] << " HARP (" << rep.harpRejected[n - 1] << " gated out) + "
                    << rep.surfaceSamples[n - 1] << " surface samples";
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

Trajectories taggedTrajectories(const std::vector<ControlPoint>& points, const TaggedMotion& m, const std::vector<double>& tfTimes) {
  if (m.frames.size() != tfTimes.size()) throw InputError("tagged trajectories: one motion per TF expected");
  Trajectories t;
  t.times = tfTimes;
  for (const ControlPoint& p : points) t.names.push_back(p.name);
  for (const TaggedFrameMotion& f : m.frames) {
    std::vector<Vec3> row;
    for (const ControlPoint& p : points) row.push_back(f.forward(p.position));
    t.positions.push_back(row);
  }
  return t;
}

}  // namespace orosim::motion
