// A finite-element soft-tissue body in the total-Lagrangian formulation: reference mesh,
// matrix and fibre materials, muscle bundles with activations, element-wise incompressibility
// (mixed pressure per element, statically condensed, with an augmented-Lagrangian
// multiplier for "hard" incompressibility), consistent mass, gravity, and assembly of the
// internal force and its consistent tangent into a fixed sparse pattern.
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>
#include <vector>

#include "fem/material.h"
#include "src/core/mesh.h"

namespace orosim::fem {

using SparseMatrix = Eigen::SparseMatrix<double>;  // column-major, 3 DOF per node (x, y, z)
using Vector = Eigen::VectorXd;

enum class Incompressibility {
  None,  // the material's own (compressible) response at every quadrature point
  Soft,  // deviatoric response + a per-element (mean-dilatation) bulk term K/2 (Jbar - 1)^2
  Hard   // as Soft, plus a per-element pressure multiplier updated until |Jbar - 1| <= tol
};
Incompressibility parseIncompressibility(const std::string& name, const std::string& where);

enum class Integration {
  Full,             // full Gauss rule for everything
  SelectiveReduced  // (None only) deviatoric at the full rule, volumetric on the element-mean dilatation
};

struct FeSettings {
  double density = 1040.0;
  Incompressibility incompressibility = Incompressibility::Hard;
  Integration integration = Integration::Full;
  double bulkModulus = 0.0;      // Soft: K; Hard: the penalty K (0 -> 100 x shear modulus)
  double volumeTolerance = 1e-3; // Hard: accepted max |Jbar - 1| (0.1 % per element)
  double massDamping = 0.0;      // Rayleigh alpha, 1/s
  // "Stiffness" damping beta, s: a Kelvin-Voigt viscous stress with viscosities beta times
  // the small-strain moduli (FeModel::assembleViscous), i.e. beta K at rest, dissipative and
  // objective at any deformation and activation.
  double stiffnessDamping = 0.0;
  Vec3 gravity = Vec3::Zero();   // m/s^2
};

struct FeBundle {
  std::string name;
  std::vector<int> elements;
  std::vector<Vec3> fibres;  // unit reference fibre per element of `elements`
  double activation = 0.0;
};

// Thrown by assembly when an element is inverted (det F <= 0 at a quadrature point).
class InvertedElement : public std::runtime_error {
 public:
  InvertedElement(int element, double detF);
  int element;
  double detF;
};

class FeModel {
 public:
  FeModel(core::VolumeMesh restMesh, std::unique_ptr<Material> matrix, std::unique_ptr<FibreMaterial> fibre,
          const FeSettings& settings);

  const core::VolumeMesh& mesh() const { return mesh_; }
  int numNodes() const { return static_cast<int>(mesh_.nodes.size()); }
  int numDofs() const { return 3 * numNodes(); }
  const FeSettings& settings() const { return settings_; }
  const Material& matrixMaterial() const { return *matrix_; }

  // Bundles (an element may belong to several, each with its own fibre).
  int addBundle(FeBundle b);
  const std::vector<FeBundle>& bundles() const { return bundles_; }
  int bundleIndex(const std::string& name) const;  // -1 when absent
  void setActivation(int bundle, double a);
  void setActivations(const std::vector<double>& a);

  // Internal (elastic + volumetric + fibre) force f(x) and its tangent K = df/dx at nodal
  // positions x (3N), written into `f` and (when non-null) `K`, which has the fixed pattern
  // pattern(). Returns the stored energy. Throws InvertedElement.
  double assemble(const Vector& x, Vector* f, SparseMatrix* K) const;
  // The internal force of the listed elements only (each listed once), into `f` (3N, zeroed
  // first): what those elements add to assemble()'s f. A change of some bundles'
  // activations changes assemble()'s f by the change of this sum over their elements.
  void assembleElements(const Vector& x, const std::vector<int>& elements, Vector* f) const;
  // Viscous matrix C(x) of the stiffness damping: the damping force is beta C(x_n) v, with
  // v^T C v = integral over the current element of 2 mu |dev sym grad v|^2 + kappa (div v)^2
  // (the divergence on the element mean where the elastic volumetric term is). mu is the
  // matrix material's small-strain shear modulus times its activation stiffening, kappa the
  // volumetric modulus the element uses. At rest C equals the elastic tangent K of the
  // matrix material; unlike K(x) it is positive semi-definite for every x (so the damping
  // never adds energy, also when active fibre stress makes K indefinite) and vanishes for
  // rigid velocities. Same pattern as pattern().
  void assembleViscous(const Vector& x, SparseMatrix* C) const;
  // Element volume ratios Jbar = v / V at x, and the total volume (m^3).
  std::vector<double> volumeRatios(const Vector& x) const;
  double volume(const Vector& x) const;

  // Hard incompressibility: per-element pressure multipliers (Pa) of the augmented
  // Lagrangian; the update sets lambda_e += K (Jbar_e - 1) from the given volume ratios.
  const std::vector<double>& pressureMultipliers() const { return lambda_; }
  void setPressureMultipliers(const std::vector<double>& l) { lambda_ = l; }
  void updatePressureMultipliers(const std::vector<double>& volumeRatios);
  double penaltyBulkModulus() const { return kappa_; }
  void setPenaltyBulkModulus(double k) { kappa_ = k; }
  // Hard incompressibility: an extra volumetric stiffness (Pa) in the tangent only, not in
  // the force (for a linear response that stays isochoric as the multipliers would make it).
  void setExtraVolumetricTangent(double k) { extraTangent_ = k; }
  // What setExtraVolumetricTangent(k) adds to assemble()'s tangent at x, added to K (on the
  // global pattern) on its own: k sum_e dv_e dv_e^T / V_e over the elements (hard
  // incompressibility only; otherwise nothing).
  void addExtraVolumetricTangent(const Vector& x, double k, SparseMatrix* K) const;

  // Scale of the matrix material's elastic response (its stress, tangent and energy, and
  // without a separate incompressibility term its bulk part): 1 by default. The diagnosis's
  // "passive stiffness wrong" candidate (src/diagnose) fits it; the viscous damping matrix
  // (assembleViscous) is not scaled. InputError unless s > 0.
  void setMatrixScale(double s);
  double matrixScale() const { return matrixScale_; }

  const SparseMatrix& pattern() const { return pattern_; }  // zeros in the global pattern
  const SparseMatrix& massMatrix() const { return M_; }     // consistent mass, same pattern
  const Vector& gravityForce() const { return fg_; }       // M g
  // M times the uniform acceleration field g (N per DOF): the gravity force for g.
  Vector uniformLoad(const Vec3& g) const;
  // Changes the gravity acceleration (m/s^2) from here on.
  void setGravity(const Vec3& g);
  Vector restPositions() const;
  // Counters for benchmarks: assemblies done and the wall time spent in them.
  long assemblyCount() const { return assemblies_; }
  double assemblySeconds() const { return assemblySeconds_; }

 private:
  struct QP {
    Eigen::Matrix<double, 10, 3> dNdX;  // rows 0..n-1
    double w0;                          // weight x det J0
  };
  void precompute();
  // Element kernels, fixed-size per node count N (4 tet, 5 pyramid, 6 wedge, 8 hex).
  template <int N>
  double elementForce(int e, const Vector& x, Eigen::Matrix<double, 3 * N, 1>& fe, Eigen::Matrix<double, 3 * N, 3 * N>* Ke) const;
  template <int N>
  void volumeTerm(int e, const Vector& x, double& v, Eigen::Matrix<double, 3 * N, 1>& dv,
                  Eigen::Matrix<double, 3 * N, 3 * N>* d2v) const;
  template <int N>
  void elementViscous(int e, const Vector& x, Eigen::Matrix<double, 3 * N, 3 * N>& Ce) const;
  double stiffeningFactor(int e) const;  // 1 + k max(a) over the element's bundles
  template <class Body>
  void forEachElement(const Vector& x, SparseMatrix* K, Body&& body) const;
  template <class Body>
  void dispatchElement(int e, Body&& body) const;
  void checkPositions(const Vector& x) const;
  void scatterAdd(int e, const double* Ke, int M, SparseMatrix* K) const;
  template <int N>
  double assembleType(int e, const Vector& x, Vector* f, SparseMatrix* K) const;
  double elementVolume(int e, const Vector& x) const;

  core::VolumeMesh mesh_;
  std::unique_ptr<Material> matrix_;
  std::unique_ptr<FibreMaterial> fibre_;
  FeSettings settings_;
  double kappa_ = 0;
  double kappa0_ = 0;  // the penalty set at construction (the viscous matrix's volumetric modulus)
  double extraTangent_ = 0;
  double matrixScale_ = 1;
  std::vector<std::vector<QP>> qp_;
  std::vector<double> restVolume_;
  std::vector<FeBundle> bundles_;
  std::vector<std::vector<std::pair<int, int>>> elementBundles_;  // (bundle, index in bundle)
  std::vector<double> lambda_;
  SparseMatrix pattern_, M_;
  Vector fg_;
  std::vector<std::vector<int>> scatter_;  // per element: value index for (a, i, b, j)
  mutable long assemblies_ = 0;
  mutable double assemblySeconds_ = 0;
};

}  // namespace orosim::fem
