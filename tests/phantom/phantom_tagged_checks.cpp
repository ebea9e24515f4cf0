#include "tests/phantom/phantom_tagged_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "src/core/csv.h"
#include "src/core/dataset.h"
#include "src/core/dataset_jaw.h"
#include "src/core/dataset_tagged.h"
#include "src/core/element_shape.h"
#include "src/core/io_vtk.h"
#include "src/core/model_loader.h"
#include "src/core/nifti.h"
#include "src/motion/demons.h"
#include "src/motion/rigid_fit.h"
#include "src/motion/tagged_motion.h"
#include "src/phantom/sampling.h"

namespace orosim::phantomtest {

using core::Vec3;

namespace {

core::VolumeMesh truthMesh(const std::string& dir, int tf) {
  char name[64];
  std::snprintf(name, sizeof name, "/truth/tongue_%02d.vtu", tf);
  return core::readVtu(dir + name);
}

double meshVolume(const core::VolumeMesh& m) {
  double v = 0;
  for (int e = 0; e < static_cast<int>(m.cells.size()); ++e) v += core::cellVolume(m, e);
  return v;
}

// Interior material points of the truth: element centres at least `depth` mm from the TF1
// boundary's vertices.
std::vector<core::MaterialPoint> interiorPoints(const core::VolumeMesh& tf1, double depth) {
  const core::TriMesh b = tf1.boundarySurface();
  std::vector<core::MaterialPoint> out;
  for (int e = 0; e < static_cast<int>(tf1.cells.size()); ++e) {
    const core::MaterialPoint p{e, core::cellCentreXi(tf1.cells[e].type)};
    const Vec3 x = phantom::materialPosition(tf1, tf1.nodes, p);
    double d = 1e300;
    for (const Vec3& v : b.vertices) d = std::min(d, (v - x).norm());
    if (d >= depth) out.push_back(p);
  }
  return out;
}

}  // namespace

namespace {
// Every tracked pixel inside the truth tongue of each slice's HARP dense references at the
// TFs `tfs`: visit(k, truth, got) with k the TF's index in tfs, the true in-plane displacement
// of the material at the pixel and HARP's (mm).
template <class Visit>
void forEachHarpPixel(const std::string& dir, const core::TaggedSeries& s, bool sweep, const std::vector<int>& tfs, Visit visit) {
  const core::VolumeMesh tf1 = truthMesh(dir, 1);
  for (const core::TaggedSlice& slice : s.slices) {
    const std::vector<motion::DenseReference> dense = motion::harpSliceMotion(s, slice, {}, sweep);
    const core::Image a = core::readNifti(slice.tags[0].file);
    const Eigen::Matrix3d A = a.affine.topLeftCorner<3, 3>();
    const Vec3 u = A.col(0).normalized(), v = A.col(1).normalized();
    for (std::size_t k = 0; k < tfs.size(); ++k) {
      const core::VolumeMesh now = truthMesh(dir, tfs[k]);
      const phantom::MeshLocator locate(tf1, now.nodes);
      const motion::DenseReference& r = dense[tfs[k] - 1];
      for (int j = 0; j < r.tracked.dims[1]; ++j)
        for (int i = 0; i < r.tracked.dims[0]; ++i) {
          if (!r.tracked.at(i, j, 0)) continue;
          const Vec3 x = r.displacement.worldOf(i, j, 0);
          const auto p = locate.locate(x);
          if (!p) continue;  // HARP's tissue reaches a little past the tongue's edge
          const Vec3 X = phantom::materialPosition(tf1, tf1.nodes, *p);
          const Vec3 truth = u * u.dot(x - X) + v * v.dot(x - X);
          visit(k, truth, Vec3(r.displacement.at(i, j, 0, 0), r.displacement.at(i, j, 0, 1), r.displacement.at(i, j, 0, 2)));
        }
    }
  }
}
}  // namespace

void checkTaggedSlicesGiveTheTruthInPlaneMotion(const std::string& dir) {
  const core::SpeakerDataset d = core::readDataset(dir);
  ASSERT_FALSE(d.tagged.empty());
  const core::TaggedSeries s = core::readTaggedSeries(d.tagged, d.dir, d.numFrames());
  EXPECT_NO_THROW(core::validateTaggedSeries(s));
  EXPECT_EQ(s.slices.size(), 9u);
  EXPECT_EQ(s.numFrames(), 4 * (d.numFrames() - 1) + 1);  // mini: a tagged frame per truth step
  double sum = 0, moved = 0;
  int n = 0;
  forEachHarpPixel(dir, s, false, {5, d.numFrames()}, [&](std::size_t, const Vec3& truth, const Vec3& got) {
    sum += (got - truth).squaredNorm();
    moved = std::max(moved, truth.norm());
    ++n;
  });
  const double rms = std::sqrt(sum / n);
  std::printf("HARP on the phantom's SPAMM slices (SNR 20, 6 mm tags, 9 slices, TF 5 and the last): %d tissue pixels, in-plane "
              "motion up to %.1f mm, RMS error %.3f mm\n",
              n, moved, rms);
  EXPECT_GT(n, 500);
  EXPECT_GT(moved, 2.0);
  EXPECT_LT(rms, 1.0);
}

void reportHarpPerTf(const std::string& dir, bool sweep, const std::vector<int>& tfs) {
  const core::SpeakerDataset d = core::readDataset(dir);
  const core::TaggedSeries s = core::readTaggedSeries(d.tagged, d.dir, d.numFrames());
  std::vector<double> sum(tfs.size(), 0.0);
  std::vector<int> n(tfs.size(), 0), bad(tfs.size(), 0);
  forEachHarpPixel(dir, s, sweep, tfs, [&](std::size_t k, const Vec3& truth, const Vec3& got) {
    const double e2 = (got - truth).squaredNorm();
    sum[k] += e2;
    bad[k] += e2 > 9.0;
    ++n[k];
  });
  for (std::size_t k = 0; k < tfs.size(); ++k)
    std::printf("HARP %s TF %2d: %5d pixels, RMS %.3f mm, %d off by more than 3 mm\n", sweep ? "sweep" : "chain", tfs[k], n[k],
                std::sqrt(sum[k] / std::max(1, n[k])), bad[k]);
}

void checkIsotropicCineAndDemonsSurfaceMotion(const std::string& dir) {
  const core::SpeakerDataset d = core::readDataset(dir);
  ASSERT_EQ(static_cast<int>(d.cineIsotropic.size()), d.numFrames());
  const core::Image c1 = core::readNifti(d.cineIsotropic[0]);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(c1.spacing[a], 1.875, 1e-6);
  const int last = d.numFrames();
  const core::VolumeMesh tf1 = truthMesh(dir, 1), tfn = truthMesh(dir, last);
  // Volume from partial volumes (the test phantom has no cine noise).
  const core::Image cn = core::readNifti(d.cineIsotropic[last - 1]);
  double occ = 0;
  for (float v : cn.data) occ += (v - 60.0) / 140.0;
  occ *= cn.spacing.prod();
  std::printf("isotropic cine TF %d: %.0f mm^3, truth %.0f mm^3\n", last, occ, meshVolume(tfn));
  EXPECT_NEAR(occ / meshVolume(tfn), 1.0, 0.03);
  // Demons between TF1 and the last TF, with Rician noise (sigma 8, the phantom's default)
  // added here; the truth's boundary nodes and normals at TF1.
  auto noisy = [](core::Image im, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0, 8.0);
    for (float& v : im.data) {
      const double re = v + n(rng), ii = n(rng);
      v = float(std::sqrt(re * re + ii * ii));
    }
    return im;
  };
  const motion::DemonsResult r = motion::logDomainDemons(noisy(c1, 1), noisy(cn, 2));
  const core::TriMesh b = tf1.boundarySurface();
  std::vector<Vec3> normal(b.vertices.size(), Vec3::Zero());
  for (const auto& f : b.faces) {
    const Vec3 a = (b.vertices[f[1]] - b.vertices[f[0]]).cross(b.vertices[f[2]] - b.vertices[f[0]]);
    for (int v : f) normal[v] += a;
  }
  // Boundary vertex -> node (the boundary surface keeps node positions).
  double sum = 0, sumZero = 0, maxMove = 0;
  int n = 0;
  for (std::size_t v = 0; v < b.vertices.size(); ++v) {
    int node = -1;
    for (std::size_t k = 0; k < tf1.nodes.size() && node < 0; ++k)
      if ((tf1.nodes[k] - b.vertices[v]).squaredNorm() < 1e-12) node = int(k);
    if (node < 0 || normal[v].norm() == 0) continue;
    const Vec3 nv = normal[v].normalized();
    const Vec3 truth = tfn.nodes[node] - tf1.nodes[node];
    const Vec3 got = r.displacement(b.vertices[v]);
    sum += std::pow(nv.dot(got - truth), 2);
    sumZero += std::pow(nv.dot(truth), 2);
    maxMove = std::max(maxMove, truth.norm());
    ++n;
  }
  const double rms = std::sqrt(sum / n), rms0 = std::sqrt(sumZero / n);
  std::printf("demons TF1 -> TF %d on the isotropic cine (Rician sigma 8): %d truth boundary nodes moving up to %.1f mm; normal "
              "motion RMS error %.3f mm (no-motion estimate %.3f mm), intensity error %.4f -> %.4f\n",
              last, n, maxMove, rms, rms0, r.initialError, r.finalError);
  EXPECT_LT(rms, 1.0);
  EXPECT_LT(rms, 0.3 * rms0);
}

void checkTaggedPipelineFieldIsAccurateAndIncompressible(const std::string& dir, const motion::TaggedMotionOptions& o) {
  const core::SpeakerDataset d = core::readDataset(dir);
  const motion::TaggedMotion m = motion::taggedMotion(d, o);
  const core::VolumeMesh tf1 = truthMesh(dir, 1);
  const std::vector<core::MaterialPoint> pts = interiorPoints(tf1, 4.0);
  ASSERT_GT(pts.size(), 50u);
  double sumAll = 0, worstDiv = 0, worstDet = 0, maxMove = 0;
  int nAll = 0;
  for (int tf = 2; tf <= d.numFrames(); ++tf) {
    const core::VolumeMesh now = truthMesh(dir, tf);
    double sum = 0;
    for (const core::MaterialPoint& p : pts) {
      const Vec3 X = phantom::materialPosition(tf1, tf1.nodes, p), x = phantom::materialPosition(tf1, now.nodes, p);
      const Vec3 got = m.frames[tf - 1].forward(X);
      sum += (got - x).squaredNorm();
      maxMove = std::max(maxMove, (x - X).norm());
      worstDiv = std::max(worstDiv, std::abs(m.frames[tf - 1].divergence(x)));
      worstDet = std::max(worstDet, std::abs(m.frames[tf - 1].referenceGradient(x).determinant() - 1));
    }
    sumAll += sum;
    nAll += static_cast<int>(pts.size());
    std::printf("  TF %d: %d HARP (%d gated out) + %d surface samples, flow iterations %d, interior RMS %.3f mm\n", tf, m.report.harpSamples[tf - 1],
                m.report.harpRejected[tf - 1], m.report.surfaceSamples[tf - 1], m.report.flowIterations[tf - 1], std::sqrt(sum / pts.size()));
  }
  const double rms = std::sqrt(sumAll / nAll);
  std::printf("E-IDEA (HARP + demons) on the mini phantom: %zu interior points (>= 4 mm deep), motion up to %.1f mm: RMS %.3f mm; "
              "max |div v| %.1e /mm, max |det(dX/dx) - 1| %.1e; %.1f s\n",
              pts.size(), maxMove, rms, worstDiv, worstDet, m.report.seconds);
  EXPECT_GT(maxMove, 3.0);
  EXPECT_LT(rms, 1.0);
  EXPECT_LT(worstDiv, 1e-9);   // the velocity spline is divergence-free by construction
  EXPECT_LT(worstDet, 1e-3);   // the flow keeps volume up to the RK4 error
}

void checkJawPointsGiveTheMandiblePose(const std::string& dir) {
  const core::SpeakerDataset d = core::readDataset(dir);
  ASSERT_FALSE(d.jawPoints.empty());
  const core::JawPoints jp = core::readJawPoints(d.jawPoints, d.numFrames());
  EXPECT_EQ(jp.names.size(), 20u);
  const core::CsvTable bodies = core::readCsv(dir + "/truth/bodies.csv");
  const core::LoadedModel L = core::loadModel(dir + "/truth/model/model.json");
  const core::BodySpec* mand = L.spec.body("mandible");
  ASSERT_TRUE(mand);
  Vec3 incisor = Vec3::Zero();
  for (const auto& mk : mand->markers)
    if (mk.name == "lower_incisor") incisor = mk.position * 1e3;
  double worst = 0, moved = 0;
  for (int tf = 2; tf <= d.numFrames(); ++tf) {
    const motion::RigidFit f = motion::fitRigid(jp.positions[0], jp.positions[tf - 1], "jaw points");
    const auto& row = bodies.rows[tf - 1];
    const Vec3 t(row[bodies.column("mandible_x")], row[bodies.column("mandible_y")], row[bodies.column("mandible_z")]);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(row[bodies.column("mandible_rx")], Vec3::UnitX()) *
                               Eigen::AngleAxisd(row[bodies.column("mandible_ry")], Vec3::UnitY()) *
                               Eigen::AngleAxisd(row[bodies.column("mandible_rz")], Vec3::UnitZ()))
                                  .toRotationMatrix();
    const Vec3 truth = R * (incisor - mand->com * 1e3) + t;  // the body frame sits at the COM at rest
    worst = std::max(worst, (f.transform(incisor) - truth).norm());
    moved = std::max(moved, (truth - incisor).norm());
  }
  std::printf("jaw from %zu chin points (0.3 mm noise): lower incisor moves up to %.2f mm, error at most %.3f mm\n", jp.names.size(),
              moved, worst);
  EXPECT_LT(worst, 0.4);
}

}  // namespace orosim::phantomtest
