// ICP + ASAP on the template tongue surface (mm) registered to a smooth 3 mm warp of itself,
// then volume transfer and mesh repair; one core. Baseline measured in the same run: one
// nearest-point pass (every template vertex queried against the target's triangle tree),
// the unit of work ICP repeats twice (both directions) per iteration.
// Usage: orosim_bench_icp [repeats=5] [refine=0]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "bench/bench_clock.h"
#include "registration/icp_asap.h"
#include "registration/mesh_repair.h"
#include "registration/surface_distance.h"
#include "registration/volume_transfer.h"
#include "src/core/closest_point.h"
#include "src/template/generator.h"

using namespace orosim;
using orosim::bench::Clock;
using orosim::bench::since;
using core::Vec3;


int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 5;
  tmpl::TemplateParams p;
  p.refine = argc > 2 ? std::atoi(argv[2]) : 0;
  core::VolumeMesh tongue = tmpl::generateTemplate(p).tongue;
  tongue.scale(1000);  // mm
  const core::TriMesh surface = tongue.boundarySurface();
  // Smooth warp: 8 Gaussian bumps (sigma 20 mm) scaled to a 3 mm mean displacement.
  std::mt19937 rng(11);
  std::normal_distribution<double> nd;
  std::vector<Vec3> c, a;
  for (int k = 0; k < 8; ++k) {
    c.push_back(surface.vertices[rng() % surface.vertices.size()]);
    a.push_back(Vec3(nd(rng), nd(rng), nd(rng)));
  }
  const auto u = [&](const Vec3& x) {
    Vec3 d = Vec3::Zero();
    for (int k = 0; k < 8; ++k) d += a[k] * std::exp(-(x - c[k]).squaredNorm() / 800.0);
    return d;
  };
  double mean = 0;
  for (const Vec3& v : surface.vertices) mean += u(v).norm();
  mean /= static_cast<double>(surface.vertices.size());
  core::TriMesh target = surface;
  for (Vec3& v : target.vertices) v += u(v) * (3.0 / mean);

  // Baseline: one nearest-point pass.
  const core::TriangleTree tree(target);
  double sink = 0;
  const auto t0 = Clock::now();
  const int passes = 200;
  for (int r = 0; r < passes; ++r)
    for (const Vec3& v : surface.vertices) sink += tree.distance(v);
  const double pass = since(t0) / passes;

  double icpTime = 1e300, transferTime = 1e300, repairTime = 1e300;
  registration::IcpAsapResult icp;
  registration::MeshRepairReport rep;
  for (int r = 0; r < repeats; ++r) {
    auto t = Clock::now();
    icp = registration::registerIcpAsap(surface, target);
    icpTime = std::min(icpTime, since(t));
    t = Clock::now();
    registration::VolumeTransferResult vt = registration::transferVolume(tongue, icp.surface.vertices);
    transferTime = std::min(transferTime, since(t));
    registration::MeshRepairOptions o;
    o.surfaceTolerance = 0.1;
    t = Clock::now();
    rep = registration::repairMesh(vt.mesh, &target, o);
    repairTime = std::min(repairTime, since(t));
  }
  const double dist = registration::surfaceDistance(icp.surface, target).symmetricMean;
  std::printf("template tongue surface: %zu vertices, %zu faces; %d elements (best of %d runs, one core)\n",
              surface.vertices.size(), surface.faces.size(), static_cast<int>(tongue.cells.size()), repeats);
  std::printf("baseline nearest-point pass      %9.3f ms\n", 1e3 * pass);
  std::printf("ICP + ASAP (%3zu iterations)      %9.3f ms  = %7.1f passes (%.1f a iteration), symmetric distance %.4f mm\n",
              icp.history.size(), 1e3 * icpTime, icpTime / pass, icpTime / pass / static_cast<double>(icp.history.size()), dist);
  std::printf("volume transfer                  %9.3f ms  = %7.1f passes\n", 1e3 * transferTime, transferTime / pass);
  std::printf("mesh repair (%d sweeps)           %9.3f ms  = %7.1f passes, mean shape %.4f -> %.4f\n", rep.sweeps,
              1e3 * repairTime, repairTime / pass, rep.before.shape.mean, rep.after.shape.mean);
  return sink > 0 ? 0 : 1;
}
