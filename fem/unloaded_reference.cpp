#include "fem/unloaded_reference.h"

#include <string>

#include "fem/component_builder.h"
#include "fem/fe_solver.h"
#include "src/core/error.h"

namespace orosim::fem {

UnloadedResult unloadedReference(const core::FeComponentSpec& spec, const core::VolumeMesh& loaded, const Vec3& gravity,
                                 const std::vector<int>& fixed, const UnloadedOptions& o) {
  if (o.maxIterations < 1 || !(o.tolerance > 0)) throw InputError("unloaded reference: expected max iterations >= 1 and a tolerance > 0");
  const int n = static_cast<int>(loaded.nodes.size());
  std::vector<char> held(n, 0);
  for (int v : fixed) {
    if (v < 0 || v >= n) throw InputError("unloaded reference: fixed node " + std::to_string(v) + " is not in the mesh");
    held[v] = 1;
  }
  UnloadedResult r;
  r.rest = loaded.nodes;
  core::VolumeMesh mesh = loaded;
  for (r.iterations = 1; r.iterations <= o.maxIterations; ++r.iterations) {
    mesh.nodes = r.rest;
    std::unique_ptr<FeModel> model = buildComponent(spec, mesh, gravity, "unloaded reference of '" + spec.name + "'");
    FeSolver solver(*model);
    solver.fixNodes(fixed);
    try {
      solver.solveStatic();
    } catch (const NumericalError& e) {
      throw NumericalError("unloaded reference of '" + spec.name + "': the static solve of iteration " +
                           std::to_string(r.iterations) + " failed: " + e.what());
    }
    const Vector& x = solver.positions();
    r.residual = 0;
    for (int v = 0; v < n; ++v) r.residual = std::max(r.residual, (x.segment<3>(3 * v) - loaded.nodes[v]).norm());
    r.history.push_back(r.residual);
    if (r.residual <= o.tolerance) return r;
    for (int v = 0; v < n; ++v)
      if (!held[v]) r.rest[v] += loaded.nodes[v] - x.segment<3>(3 * v);
  }
  throw NumericalError("unloaded reference of '" + spec.name + "': the shape under the load is still " +
                       std::to_string(r.residual * 1e3) + " mm from the target after " + std::to_string(o.maxIterations) +
                       " iterations (tolerance " + std::to_string(o.tolerance * 1e3) + " mm)");
}

}  // namespace orosim::fem
