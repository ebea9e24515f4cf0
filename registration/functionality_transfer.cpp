#include "registration/functionality_transfer.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include "registration/anatomy_transfer.h"
#include "src/core/csv.h"
#include "src/core/element_shape.h"
#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/io_vtk.h"
#include "src/core/surface_ops.h"

namespace orosim::registration {

using core::Vec3;
using Eigen::Matrix3d;

namespace {

void requireSameSize(std::size_t a, std::size_t b, const std::string& what) {
  if (a != b)
    throw InputError("functionality transfer: the moved " + what + " has " + std::to_string(b) +
                     " vertices, expected the template's " + std::to_string(a));
}

// Rest and moved vertices of one entity key.
void entityVertices(const core::LoadedModel& t, const core::LoadedModel& m, const std::string& key, std::vector<Vec3>& rest,
                    std::vector<Vec3>& moved) {
  const auto split = key.find(':');
  const std::string kind = key.substr(0, split), name = split == std::string::npos ? "" : key.substr(split + 1);
  const auto fromMap = [&](const auto& tm, const auto& mm, auto get) {
    const auto a = tm.find(name);
    const auto b = mm.find(name);
    if (a == tm.end() || b == mm.end()) throw InputError("functionality transfer: unknown entity '" + key + "'");
    rest = get(a->second), moved = get(b->second);
  };
  if (kind == "component")
    fromMap(t.components, m.components, [](const core::VolumeMesh& v) { return v.nodes; });
  else if (kind == "body")
    fromMap(t.bodySurfaces, m.bodySurfaces, [](const core::TriMesh& s) { return s.vertices; });
  else if (kind == "surface")
    fromMap(t.surfaces, m.surfaces, [](const core::TriMesh& s) { return s.vertices; });
  else if (key == "airway")
    rest = t.airway.vertices, moved = m.airway.vertices;
  else
    throw InputError("functionality transfer: unknown entity key '" + key +
                     "' (expected component:NAME, body:NAME, surface:NAME or airway)");
  requireSameSize(rest.size(), moved.size(), "'" + key + "'");
}

double pathLength(const core::PointMuscleSpec& m) {
  std::vector<Vec3> pts{m.origin.point};
  for (const auto& v : m.via) pts.push_back(v.point);
  pts.push_back(m.insertion.point);
  double L = 0;
  for (std::size_t k = 1; k < pts.size(); ++k) L += (pts[k] - pts[k - 1]).norm();
  return L;
}

Vec3 carryNormal(const Matrix3d& A, const Vec3& n) {
  const Vec3 m = A.inverse().transpose() * n;
  return m.norm() > 0 ? Vec3(m.normalized()) : n;
}

// A point inside the template's mesh `rest` carried to the same natural coordinates of the
// same element of `now` (same connectivity). InputError when the point is in no element.
Vec3 embeddedPoint(const core::VolumeMesh& rest, const core::VolumeMesh& now, const Vec3& X, const std::string& muscle) {
  const std::optional<core::MaterialPoint> p = core::locatePoint(rest, X);
  if (!p) throw InputError("functionality transfer: muscle '" + muscle + "': its end inside the tongue lies in no element of the template");
  return core::materialPosition(rest, now.nodes, *p);
}

}  // namespace

core::LoadedModel transferFunctionality(const core::LoadedModel& templ, const core::LoadedModel& moved,
                                        const std::vector<std::vector<std::string>>& groups,
                                        FunctionalityTransferReport* report, const FunctionalityTransferOptions& o) {
  FunctionalityTransferReport rep;
  core::LoadedModel out;
  out.path = templ.path;
  out.spec = templ.spec;
  core::ModelSpec& spec = out.spec;

  // Geometry: the moved meshes with the template's connectivity and data.
  for (const auto& [name, mesh] : templ.components) {
    const auto it = moved.components.find(name);
    if (it == moved.components.end()) throw InputError("functionality transfer: no moved mesh for component '" + name + "'");
    requireSameSize(mesh.nodes.size(), it->second.nodes.size(), "component '" + name + "'");
    core::VolumeMesh v = mesh;
    v.nodes = it->second.nodes;
    out.components[name] = std::move(v);
  }
  const auto moveSurfaces = [&](const std::map<std::string, core::TriMesh>& t, const std::map<std::string, core::TriMesh>& m,
                                std::map<std::string, core::TriMesh>& dst, const std::string& what) {
    for (const auto& [name, s] : t) {
      const auto it = m.find(name);
      if (it == m.end()) throw InputError("functionality transfer: no moved surface for " + what + " '" + name + "'");
      requireSameSize(s.vertices.size(), it->second.vertices.size(), what + " '" + name + "'");
      core::TriMesh x = s;
      x.vertices = it->second.vertices;
      dst[name] = std::move(x);
    }
  };
  moveSurfaces(templ.bodySurfaces, moved.bodySurfaces, out.bodySurfaces, "body");
  moveSurfaces(templ.surfaces, moved.surfaces, out.surfaces, "surface");
  rep.surfaces = static_cast<int>(out.surfaces.size());
  requireSameSize(templ.airway.vertices.size(), moved.airway.vertices.size(), "airway");
  out.airway = templ.airway;
  out.airway.vertices = moved.airway.vertices;

  // Point transfers: one per body surface, one per subgroup, one for the airway.
  std::map<std::string, std::unique_ptr<PointTransfer>> bodyT;
  for (const auto& [name, s] : templ.bodySurfaces)
    if (s.vertices.size() >= 4) bodyT[name] = std::make_unique<PointTransfer>(s.vertices, out.bodySurfaces[name].vertices, o.h);
  std::vector<std::unique_ptr<PointTransfer>> groupT;
  for (const auto& g : groups) {
    std::vector<Vec3> rest, mv;
    for (const std::string& key : g) {
      std::vector<Vec3> r, m;
      entityVertices(templ, moved, key, r, m);
      rest.insert(rest.end(), r.begin(), r.end());
      mv.insert(mv.end(), m.begin(), m.end());
    }
    if (rest.size() >= 4) groupT.push_back(std::make_unique<PointTransfer>(rest, mv, o.h));
  }
  if (groupT.empty()) throw InputError("functionality transfer: expected at least one subgroup with 4 or more vertices");
  const auto groundTransfer = [&](const Vec3& p) -> const PointTransfer& {
    std::size_t best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < groupT.size(); ++g) {
      const double d = groupT[g]->distance(p);
      if (d < bd) bd = d, best = g;
    }
    return *groupT[best];
  };
  const auto transferFor = [&](const std::string& body, const Vec3& p) -> const PointTransfer& {
    const auto it = bodyT.find(body);
    if (it != bodyT.end()) return *it->second;
    return groundTransfer(p);
  };
  const auto movePoint = [&](const std::string& body, const Vec3& p) { return transferFor(body, p)(p); };

  // FE components: fibres pushed forward.
  for (const core::FeComponentSpec& c : spec.components) {
    core::VolumeMesh& mesh = out.components.at(c.name);
    const core::VolumeMesh& rest = templ.components.at(c.name);
    const std::vector<Matrix3d> F = elementDeformationGradients(rest, mesh.nodes);
    std::set<std::string> fields;
    for (const core::BundleSpec& b : c.bundles) {
      ++rep.bundles;
      if (!mesh.elementSets.count(b.elementSet))
        throw InputError("functionality transfer: component '" + c.name + "' bundle '" + b.name + "': no element set '" +
                         b.elementSet + "'");
      fields.insert(b.fibreField);
    }
    for (const std::string& f : fields) {
      auto it = mesh.cellData.find(f);
      if (it == mesh.cellData.end() || it->second.ncomp != 3)
        throw InputError("functionality transfer: component '" + c.name + "': no 3-component fibre field '" + f + "'");
      std::vector<double>& v = it->second.values;
      for (std::size_t e = 0; e < mesh.cells.size(); ++e) {
        const Vec3 a(v[3 * e], v[3 * e + 1], v[3 * e + 2]);
        if (a.norm() == 0) continue;
        const Vec3 b = (F[e] * a).normalized();
        for (int k = 0; k < 3; ++k) v[3 * e + k] = b[k];
        ++rep.fibreElements;
      }
      ++rep.fibreFields;
    }
  }

  // Bodies.
  for (core::BodySpec& b : spec.bodies) {
    for (core::MarkerSpec& mk : b.markers) mk.position = movePoint(b.name, mk.position), ++rep.markers;
    for (auto& [name, p] : b.landmarks) p = movePoint(b.name, p), ++rep.landmarks;
    const auto s0 = templ.bodySurfaces.find(b.name);
    if (s0 == templ.bodySurfaces.end()) continue;
    const core::TriMesh& s1 = out.bodySurfaces.at(b.name);
    if (!b.fixed && b.mass > 0 && core::surfaceTopology(s1).watertight() && core::enclosedVolume(s0->second) > 0 &&
        core::enclosedVolume(s1) > 0) {
      const double density = b.mass / core::enclosedVolume(s0->second);
      const core::MassProperties mp = core::solidMassProperties(s1, density);
      b.mass = mp.mass;
      b.com = mp.centroid;
      b.inertia = mp.inertia;
    } else if (!b.fixed) {
      b.com = movePoint(b.name, b.com);
    }
  }
  // Joints.
  for (core::JointSpec& j : spec.joints) {
    ++rep.joints;
    if (j.type == "tmj") {
      const Vec3 c0 = j.condyle;
      j.condyle = movePoint(j.body, c0);
      const PointTransfer& g = j.parent == "ground" ? groundTransfer(c0) : transferFor(j.parent, c0);
      const double angle0 = std::acos(std::clamp(j.eminenceNormal.z(), -1.0, 1.0)) * 180 / M_PI;
      const bool angleFromNormal = std::abs(angle0 - j.eminenceAngleDeg) < 1e-6;
      j.eminenceNormal = carryNormal(g.jacobian(c0), j.eminenceNormal);
      if (angleFromNormal) j.eminenceAngleDeg = std::acos(std::clamp(j.eminenceNormal.z(), -1.0, 1.0)) * 180 / M_PI;
    }
    if (!j.points.empty()) {
      Vec3 mean = Vec3::Zero();
      for (const Vec3& p : j.points) mean += p;
      mean /= static_cast<double>(j.points.size());
      const PointTransfer& g = j.parent == "ground" ? groundTransfer(mean) : transferFor(j.parent, mean);
      j.normal = carryNormal(g.jacobian(mean), j.normal);
      for (Vec3& p : j.points) p = movePoint(j.body, p);
    }
  }
  // Point-to-point muscles.
  for (core::PointMuscleSpec& m : spec.muscles) {
    const double L0 = pathLength(m);
    for (core::MuscleEndpoint* e : {&m.origin, &m.insertion}) {
      const auto c = out.components.find(e->body);
      if (c == out.components.end()) {
        e->point = movePoint(e->body, e->point);
      } else if (e->node >= 0 && e->node < static_cast<int>(c->second.nodes.size())) {
        e->point = c->second.nodes[e->node];  // an end on an FE node goes with the node
      } else {
        e->point = embeddedPoint(templ.components.at(e->body), c->second, e->point, m.name);  // with its element
      }
    }
    for (auto& v : m.via) v.point = movePoint(v.body, v.point), ++rep.viaPoints;
    const double L1 = pathLength(m);
    if (L0 > 0 && L1 > 0) {
      const double r = L1 / L0;
      m.optLength *= r;
      m.maxLength *= r;
      rep.maxMuscleLengthChange = std::max(rep.maxMuscleLengthChange, std::abs(r - 1));
    }
    ++rep.muscles;
  }
  // Attachments and exciters: names and node sets carry over; check they still resolve.
  for (const core::AttachmentSpec& a : spec.attachments) {
    const auto it = out.components.find(a.component);
    if (it == out.components.end() || !it->second.nodeSets.count(a.nodeSet) || it->second.nodeSets.at(a.nodeSet).empty())
      throw InputError("functionality transfer: attachment '" + a.name + "': component '" + a.component +
                       "' has no node set '" + a.nodeSet + "'");
    ++rep.attachments;
  }
  rep.exciters = static_cast<int>(spec.exciters.size());
  for (auto& [name, pts] : spec.pointSets)
    for (Vec3& p : pts) p = groundTransfer(p)(p), ++rep.pointSetPoints;
  // The centreline moves with the airway's own deformation when there is one.
  if (!templ.centreline.empty()) {
    std::unique_ptr<PointTransfer> aw;
    if (templ.airway.vertices.size() >= 4) aw = std::make_unique<PointTransfer>(templ.airway.vertices, out.airway.vertices, o.h);
    for (const Vec3& p : templ.centreline) out.centreline.push_back(aw ? (*aw)(p) : groundTransfer(p)(p));
    rep.centrelinePoints = static_cast<int>(out.centreline.size());
  }
  core::validateModel(spec, "registered model");
  if (report) *report = rep;
  return out;
}

void writeModelDirectory(const core::LoadedModel& m, const std::string& dir) {
  namespace fs = std::filesystem;
  const auto path = [&](const core::FileRef& f) { return (fs::path(dir) / f.file).string(); };
  const auto inUnit = [](const core::FileRef& f) { return 1.0 / core::unitToMetres(f.unit, f.file); };
  const auto writeTri = [&](const core::TriMesh& s, const core::FileRef& f) {
    core::TriMesh x = s;
    x.scale(inUnit(f));
    core::SurfaceWriteOptions w;
    w.unit = f.unit;
    fs::create_directories(fs::path(path(f)).parent_path());
    core::writeSurface(path(f), x, w);
  };
  for (const core::FeComponentSpec& c : m.spec.components) {
    core::VolumeMesh v = m.components.at(c.name);
    v.scale(inUnit(c.mesh));
    fs::create_directories(fs::path(path(c.mesh)).parent_path());
    core::writeVtu(path(c.mesh), v, c.mesh.unit);
  }
  for (const core::BodySpec& b : m.spec.bodies)
    if (b.surface) writeTri(m.bodySurfaces.at(b.name), *b.surface);
  for (const core::SurfaceSpec& s : m.spec.surfaces) writeTri(m.surfaces.at(s.name), s.file);
  if (m.spec.airway) {
    writeTri(m.airway, m.spec.airway->surface);
    const core::FileRef& f = m.spec.airway->centreline;
    const double k = inUnit(f);
    core::CsvTable cl;
    cl.columns = {"x", "y", "z"};
    cl.comments = {"airway centreline, lips first", "unit: " + f.unit};
    for (const Vec3& c : m.centreline) cl.rows.push_back({c[0] * k, c[1] * k, c[2] * k});
    core::writeCsv(path(f), cl);
  }
  core::writeModelFile((fs::path(dir) / "model.json").string(), m.spec);
}

}  // namespace orosim::registration
