// The tracking error of an inverse run against a phantom's noise-free truth: the motion
// stage's control points (material points at TF1) followed through the model's VTU series
// and through the truth's per-TF meshes (truth/tongue_NN.vtu), compared at every TF after
// the first.
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "src/core/csv.h"
#include "src/core/io_vtk.h"
#include "src/phantom/sampling.h"

namespace orosim::inttest {

struct TrackingError {
  std::size_t points = 0;
  double mean = 0, worst = 0, motion = 0;  // mm; motion: the largest truth displacement
};

// `controlPoints`: the motion stage's control_points.csv (mm, TF1); `inverseDir`: the
// inverse output (tongue_0.vtu at TF1, tongue_N.vtu after step N of `step` s); TF n is at
// (n - 1) * framePeriod after TF1.
inline TrackingError trackingAgainstTruth(const std::filesystem::path& truthDir, const std::string& controlPoints,
                                          const std::filesystem::path& inverseDir, int frames, double framePeriod,
                                          double step = 0.01) {
  using core::Vec3;
  const core::CsvTable cp = core::readCsv(controlPoints);
  const core::VolumeMesh model0 = core::readVtu((inverseDir / "tongue_0.vtu").string());
  const core::VolumeMesh truth1 = core::readVtu((truthDir / "tongue_01.vtu").string());
  const phantom::MeshLocator inModel(model0), inTruth(truth1);
  std::vector<core::MaterialPoint> pm, pt;
  for (const auto& row : cp.rows) {
    const Vec3 p(row[1], row[2], row[3]);
    const auto a = inModel.locate(p), b = inTruth.locate(p);
    if (!a || !b) continue;  // a point of the coarse model outside the refined truth's boundary
    pm.push_back(*a);
    pt.push_back(*b);
  }
  EXPECT_GE(pm.size(), 30u);
  const int stepsPerTf = static_cast<int>(std::lround(framePeriod / step));
  TrackingError out;
  double sum = 0;
  int n = 0;
  for (int tf = 2; tf <= frames; ++tf) {
    char name[64];
    std::snprintf(name, sizeof name, "tongue_%02d.vtu", tf);
    const core::VolumeMesh truth = core::readVtu((truthDir / name).string());
    const core::VolumeMesh sim = core::readVtu((inverseDir / ("tongue_" + std::to_string(stepsPerTf * (tf - 1)) + ".vtu")).string());
    for (std::size_t k = 0; k < pm.size(); ++k) {
      const Vec3 xt = phantom::materialPosition(truth1, truth.nodes, pt[k]);
      const Vec3 xs = phantom::materialPosition(model0, sim.nodes, pm[k]);
      const double e = (xs - xt).norm();
      sum += e;
      out.worst = std::max(out.worst, e);
      out.motion = std::max(out.motion, (xt - phantom::materialPosition(truth1, truth1.nodes, pt[k])).norm());
      ++n;
    }
  }
  out.points = pm.size();
  out.mean = n ? sum / n : 1e9;
  return out;
}

}  // namespace orosim::inttest
