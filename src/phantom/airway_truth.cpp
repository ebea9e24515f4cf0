#include "src/phantom/airway_truth.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "src/core/closest_point.h"
#include "src/core/csv.h"
#include "src/core/error.h"
#include "src/core/implicit_surface.h"
#include "src/core/io_surface.h"
#include "src/phantom/sampling.h"
#include "src/template/anatomy.h"

namespace orosim::phantom {

using core::Vec3;

std::vector<AirwayNarrowing> parseAirwayNarrowing(const std::string& spec, const std::string& what) {
  std::vector<AirwayNarrowing> out;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto colon = item.find(':');
    AirwayNarrowing n;
    try {
      if (colon == std::string::npos) throw std::invalid_argument("no colon");
      std::size_t used = 0;
      const std::string p = item.substr(0, colon), s = item.substr(colon + 1);
      n.plane = std::stoi(p, &used);
      if (used != p.size()) throw std::invalid_argument("plane");
      n.scale = std::stod(s, &used);
      if (used != s.size()) throw std::invalid_argument("scale");
    } catch (const std::exception&) {
      throw InputError(what + ": '" + item + "': expected PLANE:SCALE (e.g. 1:0.5,12:0.6)");
    }
    out.push_back(n);
  }
  if (out.empty()) throw InputError(what + ": expected PLANE:SCALE[,PLANE:SCALE...]");
  validateAirwayNarrowing(out);
  return out;
}

void validateAirwayNarrowing(const std::vector<AirwayNarrowing>& v, int planes) {
  for (const AirwayNarrowing& n : v)
    if (n.plane < 1 || n.plane > planes || !(n.scale > 0) || !(n.scale <= 1))
      throw InputError("airway narrowing " + std::to_string(n.plane) + ":" + std::to_string(n.scale) + ": expected a plane in 1.." +
                       std::to_string(planes) + " and an area scale in (0, 1]");
}

std::vector<double> narrowingLevels(int frames, int fullFrame) {
  std::vector<double> l(frames, 0.0);
  for (int tf = 1; tf <= frames; ++tf) {
    if (fullFrame <= 1 || tf >= fullFrame) {
      l[tf - 1] = tf == 1 && fullFrame > 1 ? 0.0 : 1.0;
      continue;
    }
    const double x = static_cast<double>(tf - 1) / (fullFrame - 1);
    l[tf - 1] = 0.5 * (1 - std::cos(M_PI * x));
  }
  return l;
}

AirwayTruthBuilder::AirwayTruthBuilder(const core::TriMesh& rest, const core::VolumeMesh& tongue, const std::vector<Vec3>& restNodes,
                                       const AirwayTruthOptions& o)
    : o_(o), tongue_(tongue) {
  validateAirwayNarrowing(o.narrowing, o.planes);
  if (!(o.spacing > 0) || !(o.motionReach > 0) || !(o.maxDisplacement > 0) || !(o.tongueNear > 0)) throw InputError("airway truth: spacing, motion reach and largest displacement must be positive");
  const int nphi = 24;
  const int ns = rest.vertices.size() >= 2 ? static_cast<int>((rest.vertices.size() - 2) / nphi) : 0;
  if (ns < 2 || rest.vertices.size() != static_cast<std::size_t>(ns * nphi + 2))
    throw NumericalError("airway truth: the template airway is not a tube of " + std::to_string(nphi) + "-vertex rings and two cap centres (" +
                         std::to_string(rest.vertices.size()) + " vertices)");
  restNodes_ = restNodes;
  // The rings are 24-gons: the ellipse of the same area has its axes x sqrt(polygon / ellipse).
  const double ngon = std::sqrt(nphi / (2 * M_PI) * std::sin(2 * M_PI / nphi));
  // Each ring: centre, and the ellipse's axes from its opposite vertices (phi = 0, 180 deg in
  // the sagittal plane, 90, 270 deg lateral); a warped speaker's rings are near-ellipses.
  for (int i = 0; i < ns; ++i) {
    Vec3 c = Vec3::Zero();
    for (int k = 0; k < nphi; ++k) c += rest.vertices[i * nphi + k] / nphi;
    const Vec3 ra = 0.5 * (rest.vertices[i * nphi] - rest.vertices[i * nphi + nphi / 2]);
    const Vec3 rb = 0.5 * (rest.vertices[i * nphi + nphi / 4] - rest.vertices[i * nphi + 3 * nphi / 4]);
    if (!(ra.norm() > 0) || !(rb.norm() > 0) || std::abs(ra.normalized().dot(rb.normalized())) > 0.3)
      throw NumericalError("airway truth: ring " + std::to_string(i) + " of the template airway is not an elliptic section");
    c_.push_back(c);
    n_.push_back(ra.normalized());
    l_.push_back(rb.normalized());
    h_.push_back(ra.norm() * ngon);
    w_.push_back(rb.norm() * ngon);
  }
  core::VolumeMesh restMesh = tongue;
  restMesh.nodes = restNodes;
  const core::TriangleTree restTongue(restMesh.boundarySurface());
  for (int i = 0; i < ns; ++i) {
    t_.push_back((c_[std::min(i + 1, ns - 1)] - c_[std::max(i - 1, 0)]).normalized());
    // The tongue's side of the ring (+-1 along its sagittal axis), 0 where the tongue is not
    // next to it (lips, larynx): there both walls are fixed.
    const double up = restTongue.distance(c_[i] + h_[i] * n_[i]), down = restTongue.distance(c_[i] - h_[i] * n_[i]);
    side_.push_back(std::min(up, down) > o.tongueNear ? 0.0 : (up < down ? 1.0 : -1.0));
  }
  s_.assign(ns, 0.0);
  for (int i = 1; i < ns; ++i) s_[i] = s_[i - 1] + (c_[i] - c_[i - 1]).norm();
  // Segment buckets: a point within `reach_` of a segment is in its segment's buckets.
  double rmax = 0;
  for (int i = 0; i < ns; ++i) rmax = std::max(rmax, std::max(h_[i], w_[i]));
  reach_ = rmax + o.maxDisplacement + 2 * o.spacing + 1;
  for (int i = 0; i < ns; ++i) bbox_.extend(c_[i]);
  bbox_.extend(bbox_.min() - Vec3::Constant(reach_ + cell_));
  bbox_.extend(bbox_.max() + Vec3::Constant(reach_ + cell_));
  box_ = bbox_;
  for (int k = 0; k < 3; ++k) dims_[k] = static_cast<int>(std::ceil(bbox_.sizes()[k] / cell_));
  buckets_.assign(static_cast<std::size_t>(dims_.prod()), {});
  for (int i = 0; i + 1 < ns; ++i) {
    Eigen::AlignedBox3d b;
    b.extend(c_[i]);
    b.extend(c_[i + 1]);
    b.extend(b.min() - Vec3::Constant(reach_));
    b.extend(b.max() + Vec3::Constant(reach_));
    Eigen::Vector3i lo, hi;
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::clamp(static_cast<int>((b.min()[k] - bbox_.min()[k]) / cell_), 0, dims_[k] - 1);
      hi[k] = std::clamp(static_cast<int>((b.max()[k] - bbox_.min()[k]) / cell_), 0, dims_[k] - 1);
    }
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) buckets_[(static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x].push_back(i);
  }
}

bool AirwayTruthBuilder::project(const Vec3& x, Local& L) const {
  Eigen::Vector3i q;
  for (int k = 0; k < 3; ++k) {
    q[k] = static_cast<int>(std::floor((x[k] - bbox_.min()[k]) / cell_));
    if (q[k] < 0 || q[k] >= dims_[k]) return false;
  }
  const auto& cand = buckets_[(static_cast<std::size_t>(q[2]) * dims_[1] + q[1]) * dims_[0] + q[0]];
  if (cand.empty()) return false;
  double best = std::numeric_limits<double>::infinity();
  for (int i : cand) {
    const Vec3 d = c_[i + 1] - c_[i];
    const double u = std::clamp((x - c_[i]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const double dist = (x - (c_[i] + u * d)).squaredNorm();
    if (dist < best) {
      best = dist;
      L.seg = i;
      L.u = u;
    }
  }
  const int i = L.seg;
  const double u = L.u;
  L.c = c_[i] + u * (c_[i + 1] - c_[i]);
  L.t = ((1 - u) * t_[i] + u * t_[i + 1]).normalized();
  L.n = ((1 - u) * n_[i] + u * n_[i + 1]);
  L.n = (L.n - L.n.dot(L.t) * L.t).normalized();
  Vec3 lat = (1 - u) * l_[i] + u * l_[i + 1];
  lat = (lat - lat.dot(L.t) * L.t - lat.dot(L.n) * L.n).normalized();
  L.s = s_[i] + u * (s_[i + 1] - s_[i]);
  const Vec3 r = x - L.c;
  L.a = r.dot(L.n);
  L.b = r.dot(lat);
  L.along = -std::numeric_limits<double>::infinity();  // only beyond the end caps
  if (i == 0 && u == 0) L.along = -r.dot(t_[0]);
  if (i + 2 == static_cast<int>(c_.size()) && u == 1) L.along = r.dot(t_.back());
  return true;
}

double AirwayTruthBuilder::envelopeAt(const Local& L) const {
  const int i = L.seg;
  const double u = L.u;
  const double A = (1 - u) * h_[i] + u * h_[i + 1], B = (1 - u) * w_[i] + u * w_[i + 1];
  const double f = (std::sqrt((L.a / A) * (L.a / A) + (L.b / B) * (L.b / B)) - 1) * std::min(A, B);
  return std::max(f, L.along);
}

double AirwayTruthBuilder::wallAt(const Local& L) const {
  const int i = L.seg;
  const double side = L.u < 0.5 ? side_[i] : side_[i + 1];
  if (side != 0 && L.a * side > 0) {
    const double B = (1 - L.u) * w_[i] + L.u * w_[i + 1];
    return std::max(std::abs(L.b) - B, L.along);
  }
  return envelopeAt(L);
}

double AirwayTruthBuilder::envelope(const Vec3& x) const {
  Local L;
  if (!project(x, L)) return reach_;
  return envelopeAt(L);
}

double AirwayTruthBuilder::narrowingFactor(double s, double level) const {
  double f = 1;
  const double spacing = s_.back() / o_.planes;
  for (const AirwayNarrowing& n : o_.narrowing) {
    const double sc = spacing * (n.plane - 0.5), d = std::abs(s - sc);
    if (d >= spacing) continue;
    const double w = 0.5 * (1 + std::cos(M_PI * d / spacing));
    f *= 1 - level * (1 - n.scale) * w;
  }
  return f;
}

core::TriMesh AirwayTruthBuilder::surface(const std::vector<Vec3>& nodes, double level, double spacing) const {
  const double grid = spacing > 0 ? spacing : o_.spacing;
  if (nodes.size() != restNodes_.size()) throw InputError("airway truth: " + std::to_string(nodes.size()) + " tongue nodes, expected " + std::to_string(restNodes_.size()));
  core::VolumeMesh m = tongue_;
  m.nodes = nodes;
  const core::TriMesh boundary = m.boundarySurface();
  // The displacement of each boundary vertex (its node found by its exact position).
  std::map<std::array<double, 3>, int> nodeAt;
  for (std::size_t k = 0; k < nodes.size(); ++k) nodeAt[{nodes[k][0], nodes[k][1], nodes[k][2]}] = static_cast<int>(k);
  std::vector<Vec3> disp(boundary.vertices.size());
  double umax = 0;
  for (std::size_t v = 0; v < boundary.vertices.size(); ++v) {
    const Vec3& p = boundary.vertices[v];
    const int k = nodeAt.at({p[0], p[1], p[2]});
    disp[v] = nodes[k] - restNodes_[k];
    umax = std::max(umax, disp[v].norm());
  }
  const core::TriangleTree tree(boundary);
  const MeshLocator locator(m);
  const double reach = o_.motionReach;
  auto f = [&](const Vec3& x) {
    Local L;
    if (!project(x, L)) return reach_;
    double k = 1;  // radial scale of the narrowing about the rest centreline point
    Vec3 x1 = x;
    if (level > 0 && !o_.narrowing.empty()) {
      k = std::sqrt(narrowingFactor(L.s, level));
      if (k < 1) x1 = L.c + (x - L.c) / k;
    }
    if (k < 1) project(x1, L);
    // The fixed walls bound the air wherever the tongue goes: the rest tube on the side away
    // from the tongue, the tube's width on the tongue's side.
    const double wall = wallAt(L);
    if (wall > 2 * grid) return k * wall;
    const double e1 = envelopeAt(L);
    if (e1 > umax + 2 * grid) return k * (e1 - umax);  // beyond the reach of any displacement
    // The tongue at this TF: its signed distance, and the motion of its nearest surface point
    // carried into the air with a linear fall-off over `motionReach`, pulled back to rest.
    const core::TriangleTree::Hit h = tree.nearest(x1);
    const bool inside = locator.locate(x1).has_value();
    const auto& F = boundary.faces[h.face];
    const Vec3 &a = boundary.vertices[F[0]], &b = boundary.vertices[F[1]], &c = boundary.vertices[F[2]];
    const Vec3 n = (b - a).cross(c - a);
    const double n2 = n.squaredNorm();
    Vec3 lam(1.0 / 3, 1.0 / 3, 1.0 / 3);
    if (n2 > 0) {
      lam[1] = (h.point - a).cross(c - a).dot(n) / n2;
      lam[2] = (b - a).cross(h.point - a).dot(n) / n2;
      lam[0] = 1 - lam[1] - lam[2];
    }
    const Vec3 u = lam[0] * disp[F[0]] + lam[1] * disp[F[1]] + lam[2] * disp[F[2]];
    const double w = inside ? 1.0 : std::max(0.0, 1 - h.distance / reach);
    Local L0;
    const double env = project(x1 - w * u, L0) ? envelopeAt(L0) : reach_;
    const double tongue = inside ? h.distance : -h.distance;  // > 0 inside the tongue
    return k * std::max({env, tongue, wall});
  };
  Eigen::AlignedBox3d box;
  for (std::size_t i = 0; i < c_.size(); ++i) {
    const double r = std::max(h_[i], w_[i]) + umax + 2 * grid;
    box.extend(c_[i] - Vec3::Constant(r));
    box.extend(c_[i] + Vec3::Constant(r));
  }
  return core::meshImplicit(f, box.min(), box.max(), grid);
}

airway::SegmentedAreaFunction areaFunctionOfMm(const core::TriMesh& surfaceMm, int planes) {
  core::TriMesh m = surfaceMm;
  m.scale(1e-3);
  airway::SegmentedAirwayOptions so;
  so.planes = planes;
  return airway::segmentedAreaFunction(m, so);
}

std::string areaFunctionCsv(const std::vector<double>& times, const std::vector<airway::SegmentedAreaFunction>& frames,
                            const std::string& what) {
  core::CsvTable t;
  t.comments = {"order: lips-first", "unit: mm^2 (areas), mm (section length)",
                what + "; planes orthogonal to each TF's own centreline (estimated from the surface), evenly spaced from the lips"};
  t.columns = {"time_s"};
  const std::size_t n = frames.empty() ? 0 : frames.front().sections.size();
  for (std::size_t k = 1; k <= n; ++k) t.columns.push_back("area_" + std::to_string(k) + "_mm2");
  t.columns.push_back("section_length_mm");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    std::vector<double> row{times.at(i)};
    for (const airway::CrossSection& c : frames[i].sections) row.push_back(c.area * 1e6);
    row.push_back(frames[i].sectionLength() * 1e3);
    t.rows.push_back(row);
  }
  return core::formatCsv(t);
}

}  // namespace orosim::phantom

namespace orosim::phantom {

namespace {
std::string tfFile(const std::string& dir, int tf) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s/airway_%02d.ply", dir.c_str(), tf);
  return buf;
}
}  // namespace

nlohmann::json writeAirwayTruth(const AirwayTruthRun& r, const core::StagedDirectory& out, core::SpeakerDataset& d) {
  namespace fs = std::filesystem;
  AirwayTruthOptions opt = r.options;
  opt.narrowing = r.narrowing;
  core::TriMesh rest = r.truthTemplate.surfaces.at("airway");  // the speaker's (warped) rest airway
  rest.scale(1e3);
  std::vector<Vec3> restNodes;
  for (const Vec3& x : r.tongue.nodes) restNodes.push_back(x * 1e3);  // the mesh holds the rest posture, m
  const AirwayTruthBuilder builder(rest, r.tongue, restNodes, opt);
  int fullFrame = r.utterance.frames;
  for (const PhonemeTarget& p : r.utterance.phonemes) fullFrame = std::min(fullFrame, p.keyFrame);
  const int nf = static_cast<int>(r.frames.size());
  const std::vector<double> level = narrowingLevels(nf, fullFrame);
  fs::create_directories(out.file("airway"));
  std::mt19937 rng(r.seed * 2654435761u + 97);  // its own stream: the other samples keep theirs
  std::vector<double> times;
  std::vector<airway::SegmentedAreaFunction> clean, seg;
  core::CsvTable cl;
  cl.comments = {"ground-truth airway centreline of each TF, estimated from the truth surface itself, lips first", "unit: mm"};
  cl.columns = {"tf", "point", "x", "y", "z"};
  nlohmann::json comps = nlohmann::json::array(), zero = nlohmann::json::array();
  core::SurfaceWriteOptions w;
  w.unit = "mm";
  w.binary = true;
  for (int tf = 1; tf <= nf; ++tf) {
    const core::TriMesh s = builder.surface(r.frames[tf - 1], level[tf - 1]);
    const core::TriMesh noisy = noisySurface(s, r.surfaceNoise, rng);
    core::writeSurface(out.file(tfFile("truth", tf)), s, w);
    const std::string segPath = out.file(tfFile("airway", tf));
    core::writeSurface(segPath, noisy, w);
    d.airwaySurfaces.push_back(segPath);
    if (tf == 1) {
      const core::TriMesh segmented =
          r.segmentationSpacing > 0 ? noisySurface(builder.surface(r.frames[0], level[0], r.segmentationSpacing), r.surfaceNoise, rng) : noisy;
      core::writeSurface(out.file("surfaces/airway.ply"), segmented, w);
      d.surfaces["airway"] = out.file("surfaces/airway.ply");
    }
    clean.push_back(areaFunctionOfMm(s, opt.planes));
    seg.push_back(areaFunctionOfMm(noisy, opt.planes));
    times.push_back(r.utterance.frameTime(tf));
    const auto& c = clean.back();
    for (std::size_t k = 0; k < c.centreline.size(); ++k)
      cl.rows.push_back({double(tf), double(k), c.centreline[k][0] * 1e3, c.centreline[k][1] * 1e3, c.centreline[k][2] * 1e3});
    comps.push_back(c.components);
    int z = 0;
    for (const auto& x : c.sections) z += x.area == 0;
    zero.push_back(z);
  }
  core::writeFileAtomic(out.file("truth/area_function.csv"), areaFunctionCsv(times, clean, "ground-truth airway (clean truth surfaces)"));
  core::writeCsv(out.file("truth/airway_centrelines.csv"), cl);
  const std::string afPath = out.file("airway/area_function.csv");
  core::writeFileAtomic(afPath, areaFunctionCsv(times, seg, "segmented airway (airway/airway_NN.ply)"));
  d.airwayAreaFunction = afPath;
  nlohmann::json j;
  j["construction"] = "rest tube pulled back through the tongue motion (nearest-surface displacement, linear fall-off), minus the truth tongue, marching tetrahedra";
  j["spacing_mm"] = opt.spacing;
  j["motion_reach_mm"] = opt.motionReach;
  j["rest_centreline_length_mm"] = builder.restLength();
  nlohmann::json nar = nlohmann::json::array();
  for (const AirwayNarrowing& n : opt.narrowing) nar.push_back({{"plane", n.plane}, {"scale", n.scale}});
  j["narrowing"] = nar;
  j["narrowing_full_tf"] = fullFrame;
  j["narrowing_levels"] = level;
  j["surface_pieces_per_tf"] = comps;
  j["zero_area_planes_per_tf"] = zero;
  j["segmentation_noise_mm"] = r.surfaceNoise;
  return j;
}

}  // namespace orosim::phantom
