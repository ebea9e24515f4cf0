#include "src/core/model_loader.h"

#include <cmath>
#include <filesystem>

#include "src/core/csv.h"
#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/io_vtk.h"

namespace orosim::core {

std::string resolveModelPath(const std::string& modelPath, const FileRef& ref) {
  const std::filesystem::path f(ref.file);
  if (f.is_absolute()) return f.string();
  return (std::filesystem::path(modelPath).parent_path() / f).string();
}

namespace {

// The unit in the file (when it declares one) must agree with the model file.
void checkUnit(const std::string& file, const std::string& declared, const FileRef& ref) {
  if (!declared.empty() && declared != ref.unit)
    throw InputError(file + ": the file declares unit '" + declared + "' but the model file says '" + ref.unit +
                     "' (mixed units)");
}

TriMesh loadSurface(const std::string& modelPath, const FileRef& ref) {
  const std::string file = resolveModelPath(modelPath, ref);
  SurfaceFile s = readSurfaceFile(file);
  checkUnit(file, s.unit, ref);
  s.mesh.scale(unitToMetres(ref.unit, file));
  s.mesh.validate(file);
  return s.mesh;
}

}  // namespace

LoadedModel loadModel(const std::string& modelPath) {
  LoadedModel L;
  L.path = modelPath;
  L.spec = readModelFile(modelPath);
  for (const FeComponentSpec& c : L.spec.components) {
    const std::string file = resolveModelPath(modelPath, c.mesh);
    std::string unit;
    VolumeMesh m = readVtu(file, &unit);
    checkUnit(file, unit, c.mesh);
    m.scale(unitToMetres(c.mesh.unit, file));
    m.validate(file);
    for (const BundleSpec& b : c.bundles) {
      const std::string where = modelPath + ": component '" + c.name + "', bundle '" + b.name + "'";
      auto es = m.elementSets.find(b.elementSet);
      if (es == m.elementSets.end()) throw InputError(where + ": element set '" + b.elementSet + "' is not in " + file);
      if (es->second.empty()) throw InputError(where + ": element set '" + b.elementSet + "' is empty");
      auto ff = m.cellData.find(b.fibreField);
      if (ff == m.cellData.end() || ff->second.ncomp != 3)
        throw InputError(where + ": fibre field '" + b.fibreField + "' (3 components per cell) is not in " + file);
      for (int e : es->second) {
        const double n = ff->second.vec(e).norm();
        if (std::abs(n - 1) > 1e-6)
          throw InputError(where + ": element " + std::to_string(e) + " has a fibre of length " + std::to_string(n) +
                           ", expected a unit vector");
      }
    }
    L.components[c.name] = std::move(m);
  }
  for (const AttachmentSpec& a : L.spec.attachments) {
    const VolumeMesh& m = L.components.at(a.component);
    auto it = m.nodeSets.find(a.nodeSet);
    if (it == m.nodeSets.end() || it->second.empty())
      throw InputError(modelPath + ": attachment '" + a.name + "': node set '" + a.nodeSet + "' is missing or empty in component '" +
                       a.component + "'");
  }
  // Muscle ends on FE components: the node, given or at the point.
  for (PointMuscleSpec& mu : L.spec.muscles)
    for (MuscleEndpoint* e : {&mu.origin, &mu.insertion}) {
      const auto c = L.components.find(e->body);
      if (c == L.components.end()) continue;
      const std::vector<Vec3>& nodes = c->second.nodes;
      const std::string where = modelPath + ": muscle '" + mu.name + "': end on component '" + e->body + "'";
      if (e->node >= static_cast<int>(nodes.size()))
        throw InputError(where + ": node " + std::to_string(e->node) + " is not in the mesh (" + std::to_string(nodes.size()) +
                         " nodes)");
      if (e->node < 0) {
        int best = 0;
        for (int n = 1; n < static_cast<int>(nodes.size()); ++n)
          if ((nodes[n] - e->point).squaredNorm() < (nodes[best] - e->point).squaredNorm()) best = n;
        // Within 1 mm of a node: that node; else the end is embedded at the point (the coupled
        // model finds its element and refuses a point outside the mesh).
        if ((nodes[best] - e->point).norm() > 1e-3) continue;
        e->node = best;
      }
      e->point = nodes[e->node];
    }
  for (const BodySpec& b : L.spec.bodies)
    if (b.surface) L.bodySurfaces[b.name] = loadSurface(modelPath, *b.surface);
  for (const SurfaceSpec& s : L.spec.surfaces) L.surfaces[s.name] = loadSurface(modelPath, s.file);
  if (L.spec.airway) {
    L.airway = loadSurface(modelPath, L.spec.airway->surface);
    const std::string file = resolveModelPath(modelPath, L.spec.airway->centreline);
    const CsvTable t = readCsv(file);
    const int cx = t.column("x", file), cy = t.column("y", file), cz = t.column("z", file);
    const double s = unitToMetres(L.spec.airway->centreline.unit, file);
    for (const auto& r : t.rows) L.centreline.emplace_back(r[cx] * s, r[cy] * s, r[cz] * s);
    if (L.centreline.size() < 2) throw InputError(file + ": the centreline needs at least 2 points");
  }
  return L;
}

}  // namespace orosim::core
