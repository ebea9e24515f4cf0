#include "registration/speaker_registration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

#include "registration/surface_distance.h"
#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/log.h"
#include "src/core/quality.h"
#include "src/core/surface_ops.h"

namespace orosim::registration {

using core::Vec3;

namespace {

constexpr double kMm = 1000.0;  // m -> mm

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

core::TriMesh toMm(const core::TriMesh& m) {
  core::TriMesh x = m;
  x.scale(kMm);
  return x;
}

double diagonal(const std::vector<Vec3>& v) { return v.empty() ? 0.0 : core::boundingBox(v).diagonal().norm(); }

// A template entity: its kind, rest geometry in mm and (for FE) the boundary node map.
struct Entity {
  std::string name, key, kind;  // kind: component, body, surface, airway
  core::TriMesh surface;        // mm; for an FE component its boundary surface
  core::VolumeMesh volume;      // mm, FE only
  std::vector<int> boundaryNodes;
  int group = -1;
  const SpeakerSurface* target = nullptr;
  core::TriMesh checkedTarget;  // after the checks (holes filled ...)
  std::vector<Vec3> correspondence;  // per surface vertex: its E1 position (empty: follower)
  std::vector<double> correspondenceWeight;  // per surface vertex (empty: 1)
  std::vector<Vec3> moved;           // after E2: per surface vertex (FE: per node)
};

core::TriMesh faceSurface(const core::TriMesh& m) {  // only vertices that faces use (drops outliers)
  std::vector<int> all(m.faces.size());
  std::iota(all.begin(), all.end(), 0);
  return core::faceSubset(m, all);
}

core::TriMesh unionOf(const std::vector<const core::TriMesh*>& ms) {
  core::TriMesh u;
  for (const core::TriMesh* m : ms) {
    const int off = static_cast<int>(u.vertices.size());
    u.vertices.insert(u.vertices.end(), m->vertices.begin(), m->vertices.end());
    for (auto f : m->faces) u.faces.push_back({f[0] + off, f[1] + off, f[2] + off});
  }
  return u;
}

// Moves each boundary node onto its closest point of the target where every element around
// it still passes the floors (polishing in the repair may have lifted it off by up to the
// tolerance). Returns the largest remaining node distance to the target.
double snapBoundary(core::VolumeMesh& mesh, const std::vector<int>& boundaryNodes, const core::TriMesh& target,
                    const MeshRepairOptions& floors) {
  const SurfaceDistance dist(target);
  std::vector<std::vector<int>> cellsOf(mesh.nodes.size());
  for (std::size_t c = 0; c < mesh.cells.size(); ++c)
    for (int k = 0; k < mesh.cells[c].size(); ++k) cellsOf[mesh.cells[c][k]].push_back(static_cast<int>(c));
  const auto passes = [&](int node) {
    for (int c : cellsOf[node])
      if (elementScore(core::qualityOf(mesh, c), floors) < 1) return false;
    return true;
  };
  double worst = 0;
  for (int n : std::set<int>(boundaryNodes.begin(), boundaryNodes.end())) {
    const Vec3 old = mesh.nodes[n];
    mesh.nodes[n] = dist.closestPoint(old);
    if (!passes(n)) mesh.nodes[n] = old;
    worst = std::max(worst, (mesh.nodes[n] - dist.closestPoint(mesh.nodes[n])).norm());
  }
  return worst;
}

}  // namespace

std::vector<SpeakerSurface> readSpeakerSurfaces(const core::SpeakerDataset& d) {
  std::vector<SpeakerSurface> out;
  for (const auto& [component, path] : d.surfaces) {
    SpeakerSurface s;
    s.component = component;
    s.file = path;
    const core::SurfaceFile f = core::readSurfaceFile(path);
    if (!f.unit.empty() && f.unit != "mm")
      throw InputError(path + ": surface '" + component + "' declares unit '" + f.unit +
                       "'; expected mm (speaker datasets are in millimetres)");
    s.mesh = f.mesh;
    s.partial = std::find(d.partialSurfaces.begin(), d.partialSurfaces.end(), component) != d.partialSurfaces.end();
    out.push_back(std::move(s));
  }
  return out;
}

DistanceSummary surfaceError(const core::TriMesh& model, const core::TriMesh& target, bool partial) {
  std::vector<double> d;
  const core::TriMesh tgt = faceSurface(target);
  const SurfaceDistance toModel(model);
  for (const Vec3& v : tgt.vertices) d.push_back(toModel.distance(v));
  if (!partial) {
    const SurfaceDistance toTarget(tgt);
    for (const Vec3& v : model.vertices) d.push_back(toTarget.distance(v));
  }
  DistanceSummary s;
  s.samples = static_cast<int>(d.size());
  if (d.empty()) return s;
  for (double x : d) s.mean += x, s.max = std::max(s.max, x);
  s.mean /= static_cast<double>(d.size());
  for (double x : d) s.std += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(s.std / static_cast<double>(d.size()));
  return s;
}

QualityHistogram qualityHistogram(const core::VolumeMesh& mesh, const std::string& stage, double bin,
                                  const MeshRepairOptions& floors) {
  QualityHistogram h;
  h.stage = stage;
  h.bin = bin;
  const int nb = static_cast<int>(std::ceil(1.0 / bin - 1e-9));
  h.counts.assign(nb, 0);
  h.min = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const core::ElementQuality q = core::qualityOf(mesh, static_cast<int>(c));
    const double s = q.inverted() ? 0.0 : q.shape;
    h.counts[std::clamp(static_cast<int>(s / bin), 0, nb - 1)]++;
    h.mean += q.shape;
    h.min = std::min(h.min, q.shape);
    if (q.inverted()) ++h.inverted;
    if (elementScore(q, floors) < 1) ++h.failing;
  }
  h.elements = static_cast<int>(mesh.cells.size());
  if (h.elements > 0) h.mean /= h.elements;
  return h;
}

const std::vector<SeedError>& seedTable2() {
  static const std::vector<SeedError> t = {
      {"A", "lower jaw", 0.65, 0.59}, {"A", "lip and chin", 0.69, 0.70}, {"A", "tongue", 0.58, 0.69}, {"A", "airway", 1.08, 0.88},
      {"B", "lower jaw", 0.51, 0.45}, {"B", "lip and chin", 1.27, 1.00}, {"B", "tongue", 0.61, 0.63}, {"B", "airway", 1.07, 0.83}};
  return t;
}

SpeakerRegistrationResult registerSpeaker(const core::LoadedModel& templ, const std::vector<SpeakerSurface>& speaker,
                                          const SpeakerRegistrationOptions& o) {
  const auto tAll = std::chrono::steady_clock::now();
  SpeakerRegistrationResult res;
  RegistrationReport& rep = res.report;
  rep.templatePath = templ.path;

  // ---- template entities in mm
  std::vector<Entity> ents;
  for (const auto& [name, mesh] : templ.components) {
    Entity e;
    e.name = name, e.key = "component:" + name, e.kind = "component";
    e.volume = mesh;
    e.volume.scale(kMm);
    e.surface = e.volume.boundarySurface();
    e.boundaryNodes = boundaryNodeIds(e.volume, e.surface);
    ents.push_back(std::move(e));
  }
  for (const auto& [name, s] : templ.bodySurfaces) {
    Entity e;
    e.name = name, e.key = "body:" + name, e.kind = "body", e.surface = toMm(s);
    ents.push_back(std::move(e));
  }
  for (const auto& [name, s] : templ.surfaces) {
    Entity e;
    e.name = name, e.key = "surface:" + name, e.kind = "surface", e.surface = toMm(s);
    ents.push_back(std::move(e));
  }
  if (!templ.airway.vertices.empty()) {
    Entity e;
    e.name = "airway", e.key = "airway", e.kind = "airway", e.surface = toMm(templ.airway);
    ents.push_back(std::move(e));
  }
  const auto findEntity = [&](const std::string& n) -> Entity* {
    Entity* hit = nullptr;
    for (Entity& e : ents)
      if (e.name == n) {
        if (hit)
          throw InputError("register: the template names two entities '" + n + "' (" + hit->key + ", " + e.key +
                           "); a speaker surface must match one");
        hit = &e;
      }
    return hit;
  };

  // ---- 0. checks
  auto t0 = std::chrono::steady_clock::now();
  std::set<std::string> seen;
  for (const SpeakerSurface& s : speaker) {
    if (!seen.insert(s.component).second) throw InputError(s.file + ": a second surface for component '" + s.component + "'");
    Entity* e = findEntity(s.component);
    if (!e) {
      rep.warnings.push_back(s.file + ": surface '" + s.component + "' matches no template component, body or surface; not used");
      continue;
    }
    SurfaceCheckOptions co = o.check;
    co.mustBeClosed = !s.partial && core::surfaceTopology(e->surface).watertight();
    const double refDiag = diagonal(e->surface.vertices);
    SurfaceCheckOptions sized = co;
    if (s.partial) sized.minSizeRatio = std::min(co.minSizeRatio, 0.25);  // a part of the bone
    SurfaceCheckResult c = checkSpeakerSurface(s.mesh, s.file, s.component, refDiag, sized);
    for (const std::string& w : c.warnings) rep.warnings.push_back(w), core::logWarn() << w;
    e->target = &s;
    e->checkedTarget = std::move(c.surface);
  }
  for (const Entity& e : ents)
    if (e.kind == "component" && !e.target)
      throw InputError("register: the speaker has no surface for the template's FE component '" + e.name +
                       "' (expected a dataset surface named '" + e.name + "')");
  rep.seconds["checks"] = seconds(t0);

  // ---- 1. similarity pre-alignment on the complete surfaces together
  t0 = std::chrono::steady_clock::now();
  {
    std::vector<const core::TriMesh*> a, b;
    for (const Entity& e : ents)
      if (e.target && !e.target->partial) a.push_back(&e.surface), b.push_back(&e.checkedTarget);
    if (o.preAlign && !a.empty()) {
      SimilarityIcpOptions so;
      so.principalAxes = false;  // the identity is the start unless the search finds other axes
      so.axisRotations = o.orientationSearch;
      const SimilarityIcpResult pre = alignSimilarity(unionOf(a), unionOf(b), so);
      rep.preAlignment = pre.transform;
      rep.preAlignmentStart = pre.start;
      rep.preAlignmentCandidates = pre.candidates;
    }
  }
  rep.seconds["pre-alignment"] = seconds(t0);

  // ---- 2. correspondences per component
  t0 = std::chrono::steady_clock::now();
  for (Entity& e : ents) {
    if (!e.target) continue;
    ComponentReport cr;
    cr.name = e.name, cr.file = e.target->file, cr.partial = e.target->partial;
    cr.templateVertices = static_cast<int>(e.surface.vertices.size());
    cr.targetVertices = static_cast<int>(e.target->mesh.vertices.size());
    cr.before = surfaceError(e.surface, e.checkedTarget, cr.partial);
    const core::TriMesh start = transformed(e.surface, rep.preAlignment);
    const auto tc = std::chrono::steady_clock::now();
    if (cr.partial) {
      cr.method = "cpd";
      BoneCompletionOptions bo = o.bone;
      if (o.localBoneStart && !(bo.rigid.sigma2 > 0)) {
        // The pre-aligned template is already near the data: start CPD at the data's own
        // distance to it (4 x the median squared distance, outliers ignored by the median)
        // instead of the spread of all pairs, which let the rigid and affine stages slide
        // the template towards the visible part (mini speaker's hyoid: 4.1 mm).
        const SurfaceDistance toTemplate(start);
        std::vector<double> d2;
        for (const Vec3& v : e.checkedTarget.vertices) d2.push_back(std::pow(toTemplate.distance(v), 2));
        std::nth_element(d2.begin(), d2.begin() + d2.size() / 2, d2.end());
        bo.rigid.sigma2 = std::max(4 * d2[d2.size() / 2], 0.25);
      }
      const BoneCompletionResult b = completePartialBone(start, {}, e.checkedTarget.vertices, bo);
      e.correspondence = b.surface.vertices;
      if (o.partialSupport > 0) {
        // Where the segmentation saw the bone, CPD's surface is the correspondence; where it
        // did not, the CPD field only extrapolates: those vertices get a weight that decays
        // with their distance to the data, and anatomy transfer shapes them instead.
        const core::TriMesh data = faceSurface(e.checkedTarget);
        const SurfaceDistance toData(data);
        for (const Vec3& v : e.correspondence) {
          const double d = toData.distance(v) / o.partialSupport;
          e.correspondenceWeight.push_back(std::exp(-0.5 * d * d));
        }
      }
      cr.iterations = b.rigid.stats.iterations + (b.affine ? b.affine->stats.iterations : 0) + b.nonRigid.stats.iterations;
      cr.detail = "CPD rigid " + std::to_string(b.rigid.stats.iterations) + " + affine " +
                  std::to_string(b.affine ? b.affine->stats.iterations : 0) + " + non-rigid " +
                  std::to_string(b.nonRigid.stats.iterations) + " iterations on " + std::to_string(b.templateSample.size()) +
                  " template points";
    } else {
      cr.method = "icp-asap";
      SimilarityIcpOptions so;
      so.principalAxes = false;
      const SimilarityIcpResult pre = alignSimilarity(start, e.checkedTarget, so);
      const IcpAsapResult icp = registerIcpAsap(transformed(start, pre.transform), e.checkedTarget, o.icp);
      e.correspondence = icp.surface.vertices;
      cr.iterations = static_cast<int>(icp.history.size());
      cr.detail = "similarity ICP " + std::to_string(pre.iterations) + " fits, ICP+ASAP " +
                  std::to_string(icp.history.size()) + " iterations over " + std::to_string(o.icp.asapSchedule.size()) +
                  " levels";
    }
    cr.correspondence = surfaceError(core::TriMesh{e.correspondence, e.surface.faces}, e.checkedTarget, cr.partial);
    rep.seconds["correspondence " + e.name] = seconds(tc);
    core::logInfo() << "register: " << e.name << " (" << cr.method << ") " << cr.before.mean << " -> " << cr.correspondence.mean
                    << " mm mean surface distance";
    rep.components.push_back(cr);
  }
  rep.seconds["correspondences"] = seconds(t0);

  // ---- 3. anatomy transfer per subgroup
  t0 = std::chrono::steady_clock::now();
  std::vector<Subgroup> groups;
  for (const Subgroup& g : o.subgroups) {
    Subgroup k{g.name, {}};
    for (const std::string& m : g.members) {
      Entity* e = findEntity(m);
      if (!e || e->group >= 0) continue;
      e->group = static_cast<int>(groups.size());
      k.members.push_back(m);
    }
    if (!k.members.empty()) groups.push_back(k);
  }
  for (Entity& e : ents) {  // unlisted entities join the nearest subgroup (or one of their own)
    if (e.group >= 0) continue;
    int best = -1;
    double bd = std::numeric_limits<double>::infinity();
    for (const Entity& f : ents) {
      if (f.group < 0) continue;
      Vec3 c = Vec3::Zero();
      for (const Vec3& v : e.surface.vertices) c += v;
      c /= std::max<double>(1, e.surface.vertices.size());
      for (const Vec3& v : f.surface.vertices)
        if ((v - c).norm() < bd) bd = (v - c).norm(), best = f.group;
    }
    if (best < 0) best = static_cast<int>(groups.size()), groups.push_back({e.name, {}});
    e.group = best;
    groups[best].members.push_back(e.name);
  }
  const Eigen::Matrix3d axes = nearestAxisRotation(rep.preAlignment.R);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::vector<TransferPart> parts;
    std::vector<Entity*> members;
    int nCorr = 0;
    for (Entity& e : ents) {
      if (e.group != static_cast<int>(g)) continue;
      TransferPart p = e.kind == "component" ? TransferPart::fromVolume(e.name, e.volume) : TransferPart::fromSurface(e.name, e.surface);
      // Rest positions in the speaker's axes (the quarter and half turns of the pre-alignment;
      // ESmooth compares edge vectors with the rest's, so a speaker given in other axes would
      // otherwise pay for the turn: palate 0.034 -> 0.086 mm under a half turn).
      for (Vec3& v : p.rest) v = axes * v;
      if (!e.correspondence.empty())
        for (std::size_t k = 0; k < e.correspondence.size(); ++k) {
          p.corrVertex.push_back(e.kind == "component" ? e.boundaryNodes[k] : static_cast<int>(k));
          p.corrTarget.push_back(e.correspondence[k]);
          p.corrWeight.push_back(e.correspondenceWeight.empty() ? 1.0 : e.correspondenceWeight[k]);
        }
      if (e.kind == "component" && o.slideFe && e.target) p.slideOn = &e.checkedTarget;
      nCorr += static_cast<int>(p.corrVertex.size());
      parts.push_back(std::move(p));
      members.push_back(&e);
    }
    SubgroupReport sr;
    sr.name = groups[g].name, sr.members = groups[g].members, sr.correspondences = nCorr;
    for (const TransferPart& p : parts) sr.vertices += static_cast<int>(p.rest.size());
    if (nCorr < 3) {
      // No target in the subgroup: it follows the pre-alignment.
      for (std::size_t k = 0; k < parts.size(); ++k) {
        members[k]->moved.clear();
        for (const Vec3& v : parts[k].rest) members[k]->moved.push_back(rep.preAlignment(v));
      }
      rep.warnings.push_back("register: subgroup '" + sr.name + "' has no speaker surface; it follows the pre-alignment");
    } else {
      const AnatomyTransferResult at = transferAnatomy(parts, o.transfer);
      for (std::size_t k = 0; k < parts.size(); ++k) members[k]->moved = at.deformed[k];
      sr.links = at.links, sr.iterations = at.iterations, sr.correspondenceRms = at.correspondenceRms;
      sr.energyFirst = at.energy.front(), sr.energyLast = at.energy.back();
    }
    rep.subgroups.push_back(sr);
  }
  rep.seconds["anatomy transfer"] = seconds(t0);

  const auto registeredSurface = [&](const Entity& e) {
    core::TriMesh s = e.surface;
    if (e.kind == "component")
      for (std::size_t k = 0; k < s.vertices.size(); ++k) s.vertices[k] = e.moved[e.boundaryNodes[k]];
    else
      s.vertices = e.moved;
    return s;
  };
  for (ComponentReport& cr : rep.components) {
    const Entity* e = findEntity(cr.name);
    cr.transferred = surfaceError(registeredSurface(*e), e->checkedTarget, cr.partial);
  }

  // ---- 4. FE repair
  t0 = std::chrono::steady_clock::now();
  core::LoadedModel moved;
  moved.path = templ.path;
  for (Entity& e : ents) {
    if (e.kind != "component") continue;
    core::VolumeMesh mesh = e.volume;
    mesh.nodes = e.moved;
    auto& hs = rep.quality[e.name];
    hs.push_back(qualityHistogram(e.volume, "template", o.histogramBin, o.repair));
    hs.push_back(qualityHistogram(mesh, "transferred", o.histogramBin, o.repair));
    MeshRepairReport rr = repairMesh(mesh, &e.checkedTarget, o.repair);
    requireRepaired(rr, "register: FE component '" + e.name + "' after anatomy transfer");
    if (o.snapTolerance >= 0) {
      // Back onto the surface, then polish again with the nodes held within snapTolerance
      // of it (they may still slide along it).
      snapBoundary(mesh, e.boundaryNodes, e.checkedTarget, o.repair);
      MeshRepairOptions tight = o.repair;
      tight.surfaceTolerance = o.snapTolerance;
      const MeshRepairReport r2 = repairMesh(mesh, &e.checkedTarget, tight);
      requireRepaired(r2, "register: FE component '" + e.name + "' after snapping to the surface");
      rr.after = r2.after;
      rr.sweeps += r2.sweeps, rr.nodeMoves += r2.nodeMoves, rr.patchSmoothings += r2.patchSmoothings;
      rr.maxSurfaceDistance = r2.maxSurfaceDistance;
    }
    hs.push_back(qualityHistogram(mesh, "repaired", o.histogramBin, o.repair));
    rep.repair[e.name] = rr;
    e.moved = mesh.nodes;
    mesh.scale(1.0 / kMm);
    moved.components[e.name] = std::move(mesh);
  }
  rep.seconds["mesh repair"] = seconds(t0);

  // ---- errors of the registered surfaces
  for (ComponentReport& cr : rep.components) {
    const Entity* e = findEntity(cr.name);
    cr.after = surfaceError(registeredSurface(*e), e->checkedTarget, cr.partial);
  }

  // ---- 5. functionality transfer
  t0 = std::chrono::steady_clock::now();
  for (Entity& e : ents) {
    if (e.kind == "component") continue;
    core::TriMesh s = e.surface;
    s.vertices = e.moved;
    s.scale(1.0 / kMm);
    if (e.kind == "body") moved.bodySurfaces[e.name] = s;
    else if (e.kind == "surface") moved.surfaces[e.name] = s;
    else moved.airway = s;
  }
  std::vector<std::vector<std::string>> keys(groups.size());
  for (const Entity& e : ents) keys[e.group].push_back(e.key);
  res.model = transferFunctionality(templ, moved, keys, &rep.functionality, o.functionality);
  // A speaker given in other axes gets gravity in those axes: it turns with the quarter and
  // half turns of the pre-alignment, not with its few degrees of head posture.
  res.model.spec.gravity = axes * templ.spec.gravity;
  rep.seconds["functionality transfer"] = seconds(t0);
  rep.seconds["total"] = seconds(tAll);
  return res;
}

}  // namespace orosim::registration
