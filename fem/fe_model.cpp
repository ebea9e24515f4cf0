#include "fem/fe_model.h"

#include <Eigen/LU>
#include <type_traits>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "fem/invariants.h"
#include "src/core/element_shape.h"
#include "src/core/error.h"

namespace orosim::fem {


Incompressibility parseIncompressibility(const std::string& name, const std::string& where) {
  if (name == "none") return Incompressibility::None;
  if (name == "soft") return Incompressibility::Soft;
  if (name == "element" || name == "hard") return Incompressibility::Hard;
  throw InputError(where + ": unknown incompressibility '" + name + "' (expected none, soft or element)");
}

InvertedElement::InvertedElement(int e, double d)
    : std::runtime_error("element " + std::to_string(e) + " is inverted (det F = " + std::to_string(d) + ")"),
      element(e),
      detF(d) {}

namespace {
// Rule used for the consistent mass matrix: exact for N_a N_b on undistorted linear cells.
const std::vector<core::QuadPoint>& massRule(core::CellType t) {
  if (t == core::CellType::Tet4) return core::quadrature(core::CellType::Tet10);  // 4-point, degree 2
  return core::quadrature(t);
}
}  // namespace

FeModel::FeModel(core::VolumeMesh restMesh, std::unique_ptr<Material> matrix, std::unique_ptr<FibreMaterial> fibre,
                 const FeSettings& settings)
    : mesh_(std::move(restMesh)), matrix_(std::move(matrix)), fibre_(std::move(fibre)), settings_(settings) {
  if (!matrix_) throw InputError("FE model: a matrix material is required");
  if (!(settings_.density > 0)) throw InputError("FE model: density must be positive");
  for (const core::Cell& c : mesh_.cells)
    if (c.type == core::CellType::Tet10)
      throw InputError("FE model: tet10 elements are not supported by the FE solver (use tet4, hex8, wedge6, pyramid5)");
  mesh_.validate("FE model mesh");
  kappa_ = kappa0_ = settings_.bulkModulus > 0 ? settings_.bulkModulus : 100.0 * matrix_->shearModulus();
  if (settings_.incompressibility == Incompressibility::None && settings_.integration == Integration::SelectiveReduced &&
      !(matrix_->bulkModulus() > 0))
    throw InputError("FE model: selective-reduced integration needs a material with a bulk modulus");
  precompute();
}

void FeModel::precompute() {
  const int ne = static_cast<int>(mesh_.cells.size());
  qp_.assign(ne, {});
  restVolume_.assign(ne, 0.0);
  elementBundles_.assign(ne, {});
  lambda_.assign(ne, 0.0);
  Eigen::VectorXd N;
  Eigen::MatrixXd dN;
  auto makeRule = [&](int e, const std::vector<core::QuadPoint>& rule, std::vector<QP>& out) {
    const core::Cell& c = mesh_.cells[e];
    for (const core::QuadPoint& q : rule) {
      core::shapeFunctions(c.type, q.xi, N, dN);
      Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
      for (int a = 0; a < c.size(); ++a) J += mesh_.nodes[c.v[a]] * dN.row(a);
      QP p;
      p.dNdX.setZero();
      p.dNdX.topRows(c.size()) = dN * J.inverse();
      p.w0 = q.weight * J.determinant();
      out.push_back(p);
    }
  };
  for (int e = 0; e < ne; ++e) {
    makeRule(e, core::quadrature(mesh_.cells[e].type), qp_[e]);
    for (const QP& q : qp_[e]) restVolume_[e] += q.w0;
  }
  // Global pattern: 3x3 blocks for every pair of nodes sharing an element.
  std::vector<Eigen::Triplet<double>> trip;
  for (const core::Cell& c : mesh_.cells)
    for (int a = 0; a < c.size(); ++a)
      for (int b = 0; b < c.size(); ++b)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) trip.emplace_back(3 * c.v[a] + i, 3 * c.v[b] + j, 0.0);
  pattern_.resize(numDofs(), numDofs());
  pattern_.setFromTriplets(trip.begin(), trip.end());
  pattern_.makeCompressed();
  scatter_.assign(ne, {});
  for (int e = 0; e < ne; ++e) {
    const core::Cell& c = mesh_.cells[e];
    const int n = c.size();
    scatter_[e].resize(9 * n * n);
    for (int b = 0; b < n; ++b)
      for (int j = 0; j < 3; ++j) {
        const int col = 3 * c.v[b] + j;
        const int* begin = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[col];
        const int* end = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[col + 1];
        for (int a = 0; a < n; ++a)
          for (int i = 0; i < 3; ++i) {
            const int row = 3 * c.v[a] + i;
            const int* it = std::lower_bound(begin, end, row);
            scatter_[e][((a * 3 + i) * n + b) * 3 + j] = static_cast<int>(it - pattern_.innerIndexPtr());
          }
      }
  }
  // Consistent mass and gravity.
  M_ = pattern_;
  double* mv = M_.valuePtr();
  for (int e = 0; e < ne; ++e) {
    const core::Cell& c = mesh_.cells[e];
    const int n = c.size();
    Eigen::MatrixXd Me = Eigen::MatrixXd::Zero(n, n);
    for (const core::QuadPoint& q : massRule(c.type)) {
      core::shapeFunctions(c.type, q.xi, N, dN);
      Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
      for (int a = 0; a < n; ++a) J += mesh_.nodes[c.v[a]] * dN.row(a);
      Me += settings_.density * q.weight * J.determinant() * N * N.transpose();
    }
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (int i = 0; i < 3; ++i) mv[scatter_[e][((a * 3 + i) * n + b) * 3 + i]] += Me(a, b);
  }
  fg_ = uniformLoad(settings_.gravity);
}

void FeModel::setMatrixScale(double s) {
  if (!(s > 0) || !std::isfinite(s)) throw InputError("FE model: the matrix stiffness scale must be a positive number");
  matrixScale_ = s;
}

Vector FeModel::uniformLoad(const Vec3& g) const {
  Vector a(numDofs());
  for (int k = 0; k < numNodes(); ++k) a.segment<3>(3 * k) = g;
  return M_ * a;
}

void FeModel::setGravity(const Vec3& g) {
  if (!g.allFinite()) throw InputError("FE model: gravity must be finite");
  settings_.gravity = g;
  fg_ = uniformLoad(g);
}

int FeModel::addBundle(FeBundle b) {
  if (b.elements.size() != b.fibres.size())
    throw InputError("FE bundle '" + b.name + "': " + std::to_string(b.elements.size()) + " elements but " +
                     std::to_string(b.fibres.size()) + " fibres");
  if (!fibre_) throw InputError("FE bundle '" + b.name + "': the component has no muscle (fibre) material");
  const int id = static_cast<int>(bundles_.size());
  for (std::size_t k = 0; k < b.elements.size(); ++k) {
    const int e = b.elements[k];
    if (e < 0 || e >= static_cast<int>(mesh_.cells.size()))
      throw InputError("FE bundle '" + b.name + "': element " + std::to_string(e) + " is not in the mesh");
    if (std::abs(b.fibres[k].norm() - 1) > 1e-6)
      throw InputError("FE bundle '" + b.name + "': the fibre of element " + std::to_string(e) + " is not a unit vector");
    elementBundles_[e].emplace_back(id, static_cast<int>(k));
  }
  bundles_.push_back(std::move(b));
  return id;
}

int FeModel::bundleIndex(const std::string& name) const {
  for (std::size_t i = 0; i < bundles_.size(); ++i)
    if (bundles_[i].name == name) return static_cast<int>(i);
  return -1;
}

void FeModel::setActivation(int b, double a) {
  if (!std::isfinite(a)) throw NumericalError("FE bundle '" + bundles_.at(b).name + "': non-finite activation");
  bundles_.at(b).activation = a;
}

void FeModel::setActivations(const std::vector<double>& a) {
  if (a.size() != bundles_.size()) throw InputError("FE model: activations for " + std::to_string(a.size()) + " bundles, expected " + std::to_string(bundles_.size()));
  for (std::size_t i = 0; i < a.size(); ++i) setActivation(static_cast<int>(i), a[i]);
}

Vector FeModel::restPositions() const {
  Vector x(numDofs());
  for (int k = 0; k < numNodes(); ++k) x.segment<3>(3 * k) = mesh_.nodes[k];
  return x;
}

namespace {
constexpr int kChunk = 8;  // quadrature points stacked into one element-matrix product

// F = x_e' dN at a quadrature point, with J = det F; InvertedElement when J <= 0.
template <int N, class DN>
Eigen::Matrix3d checkedGradient(int e, const Eigen::Matrix<double, N, 3>& xe, const DN& dN, double& J) {
  const Eigen::Matrix3d F = xe.transpose() * dN;
  J = F.determinant();
  if (!(J > 0)) throw InvertedElement(e, J);
  return F;
}
}  // namespace

template <int N>
void FeModel::volumeTerm(int e, const Vector& x, double& v, Eigen::Matrix<double, 3 * N, 1>& dv,
                         Eigen::Matrix<double, 3 * N, 3 * N>* d2v) const {
  // v = sum_q w0 J, dv = sum_q w0 J g (g_a = spatial gradient of N_a, rows of dN F^-1) and
  // d2v_(ai)(bj) = sum_q w0 J (g_ai g_bj - g_aj g_bi): one product T = G W G^T over the
  // stacked points, then d2v = T minus T with each 3x3 block transposed.
  constexpr int M = 3 * N;
  const core::Cell& c = mesh_.cells[e];
  v = 0;
  dv.setZero();
  if (d2v) d2v->setZero();
  Eigen::Matrix<double, N, 3> xe;
  for (int a = 0; a < N; ++a) xe.row(a) = x.segment<3>(3 * c.v[a]).transpose();
  Eigen::Matrix<double, M, Eigen::Dynamic, Eigen::ColMajor, M, kChunk> Gs, Gw;
  const int nq = static_cast<int>(qp_[e].size());
  for (int q0 = 0; q0 < nq; q0 += kChunk) {
    const int nc = std::min(kChunk, nq - q0);
    Gs.resize(M, nc);
    Gw.resize(M, nc);
    for (int k = 0; k < nc; ++k) {
      const QP& q = qp_[e][q0 + k];
      const auto dN = q.dNdX.template topRows<N>();
      double J;
      const Eigen::Matrix3d F = checkedGradient<N>(e, xe, dN, J);
      const Eigen::Matrix<double, N, 3> g = dN * F.inverse();
      for (int a = 0; a < N; ++a) Gs.col(k).template segment<3>(3 * a) = g.row(a).transpose();
      const double wj = q.w0 * J;
      v += wj;
      Gw.col(k) = wj * Gs.col(k);
      dv += Gw.col(k);
    }
    if (d2v) d2v->noalias() += Gs * Gw.transpose();
  }
  if (!d2v) return;
  for (int a = 0; a < N; ++a)
    for (int b = a; b < N; ++b) {
      const Eigen::Matrix3d t = d2v->template block<3, 3>(3 * a, 3 * b);
      d2v->template block<3, 3>(3 * a, 3 * b) = t - t.transpose();
      if (b != a) d2v->template block<3, 3>(3 * b, 3 * a) = t.transpose() - t;  // d2v is symmetric
    }
}

template <int N>
double FeModel::elementForce(int e, const Vector& x, Eigen::Matrix<double, 3 * N, 1>& fe,
                             Eigen::Matrix<double, 3 * N, 3 * N>* Ke) const {
  constexpr int M = 3 * N;
  const core::Cell& c = mesh_.cells[e];
  fe.setZero();
  if (Ke) Ke->setZero();
  const Incompressibility inc = settings_.incompressibility;
  const bool split = inc != Incompressibility::None || settings_.integration == Integration::SelectiveReduced;
  const double stiff = stiffeningFactor(e) * matrixScale_;
  double energy = 0;
  MaterialResult r;
  // Material stiffness sum_q w0 B_q' D_q B_q as one product of the stacked B_q (6 rows a
  // point) with the stacked w0 D_q B_q; geometric stiffness sum_q w0 dN S dN' on the nodes.
  Eigen::Matrix<double, Eigen::Dynamic, M, Eigen::ColMajor, 6 * kChunk, M> Bs, DBs;
  Eigen::Matrix<double, N, N> Gsum = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 3> xe;
  for (int a = 0; a < N; ++a) xe.row(a) = x.segment<3>(3 * c.v[a]).transpose();
  const int nq = static_cast<int>(qp_[e].size());
  for (int q0 = 0; q0 < nq; q0 += kChunk) {
    const int nc = std::min(kChunk, nq - q0);
    if (Ke) {
      Bs.resize(6 * nc, M);
      DBs.resize(6 * nc, M);
    }
    for (int k = 0; k < nc; ++k) {
      const QP& q = qp_[e][q0 + k];
      const auto dN = q.dNdX.template topRows<N>();
      double J;
      const Eigen::Matrix3d F = checkedGradient<N>(e, xe, dN, J);
      const Kinematics kin(F);  // shared by the matrix and every fibre of the element
      r.tangent = Ke != nullptr;   // a force-only assembly needs no material tangent
      matrix_->evaluate(kin, split, r);
      if (stiff != 1.0) {
        r.S *= stiff;
        if (Ke) r.D *= stiff;
        r.W *= stiff;
      }
      for (const auto& [b, k2] : elementBundles_[e]) fibre_->evaluate(kin, bundles_[b].fibres[k2], bundles_[b].activation, r);
      energy += q.w0 * r.W;
      const Eigen::Matrix<double, N, 3> PG = dN * (F * r.S).transpose();  // rows: (P grad N_a)^T
      for (int a = 0; a < N; ++a) fe.template segment<3>(3 * a) += q.w0 * PG.row(a).transpose();
      if (!Ke) continue;
      auto B = Bs.template middleRows<6>(6 * k);
      for (int a = 0; a < N; ++a) {
        const double nx = dN(a, 0), ny = dN(a, 1), nz = dN(a, 2);
        B.template block<1, 3>(0, 3 * a) = nx * F.col(0).transpose();
        B.template block<1, 3>(1, 3 * a) = ny * F.col(1).transpose();
        B.template block<1, 3>(2, 3 * a) = nz * F.col(2).transpose();
        B.template block<1, 3>(3, 3 * a) = nx * F.col(1).transpose() + ny * F.col(0).transpose();
        B.template block<1, 3>(4, 3 * a) = ny * F.col(2).transpose() + nz * F.col(1).transpose();
        B.template block<1, 3>(5, 3 * a) = nx * F.col(2).transpose() + nz * F.col(0).transpose();
      }
      const Eigen::Matrix<double, 6, 6> wD = q.w0 * r.D;
      DBs.template middleRows<6>(6 * k).noalias() = wD * B;
      Gsum.noalias() += dN * (q.w0 * r.S) * dN.transpose();
    }
    if (Ke) Ke->noalias() += Bs.transpose() * DBs;
  }
  if (Ke)
    for (int a = 0; a < N; ++a)
      for (int b = 0; b < N; ++b)
        for (int i = 0; i < 3; ++i) (*Ke)(3 * a + i, 3 * b + i) += Gsum(a, b);
  if (!split) return energy;
  // Volumetric part on the element volume ratio Jbar = v / V (one pressure per element).
  double K = kappa_, lam = 0;
  if (inc == Incompressibility::None) {
    // Selective-reduced integration in its mean-dilatation form (Hughes 1980): the volumetric
    // part on the element-average dilatation, which passes the patch test on distorted cells
    // where a literal one-point rule does not.
    K = matrix_->bulkModulus() * stiff;
  } else if (inc == Incompressibility::Hard) {
    lam = lambda_[e];
  }
  const double V = restVolume_[e];
  double v;
  Eigen::Matrix<double, M, 1> dv;
  Eigen::Matrix<double, M, M> d2v;
  volumeTerm<N>(e, x, v, dv, Ke ? &d2v : nullptr);
  const double Jb = v / V;
  const double p = lam + K * (Jb - 1);
  energy += lam * (v - V) + 0.5 * K * V * (Jb - 1) * (Jb - 1);
  fe += p * dv;
  if (Ke) Ke->noalias() += ((K + (inc == Incompressibility::Hard ? extraTangent_ : 0.0)) / V) * dv * dv.transpose() + p * d2v;
  return energy;
}

double FeModel::stiffeningFactor(int e) const {
  // Activation stiffening of the matrix: 1 + k max(a) over this element's bundles.
  double amax = 0;
  for (const auto& [b, k] : elementBundles_[e]) amax = std::max(amax, bundles_[b].activation);
  return fibre_ ? 1.0 + fibre_->stiffening() * amax : 1.0;
}

void FeModel::scatterAdd(int e, const double* Ke, int M, SparseMatrix* K) const {
  // Ke is column-major M x M; scatter_ runs over (a, i, b, j): row-major over the element
  // matrix (the element matrices here are symmetric, but keep the orientation exact).
  double* val = K->valuePtr();
  const int* sc = scatter_[e].data();
  for (int r = 0; r < M; ++r)
    for (int cc = 0; cc < M; ++cc) val[*sc++] += Ke[r + cc * M];
}

template <int N>
double FeModel::assembleType(int e, const Vector& x, Vector* f, SparseMatrix* K) const {
  Eigen::Matrix<double, 3 * N, 1> fe;
  Eigen::Matrix<double, 3 * N, 3 * N> Ke;
  const double energy = elementForce<N>(e, x, fe, K ? &Ke : nullptr);
  const core::Cell& c = mesh_.cells[e];
  if (f)
    for (int a = 0; a < N; ++a) f->segment<3>(3 * c.v[a]) += fe.template segment<3>(3 * a);
  if (K) scatterAdd(e, Ke.data(), 3 * N, K);
  return energy;
}

template <int N>
void FeModel::elementViscous(int e, const Vector& x, Eigen::Matrix<double, 3 * N, 3 * N>& Ce) const {
  // Block (a, b) of the deviatoric part at a point with spatial gradients g and weight w:
  // w mu [(g_a . g_b) I + g_b g_a^T - 2/3 g_a g_b^T], from 2 mu dev(d) : d, d = sym grad v.
  // Volumetric part: kappa (div v)^2 at each point (compressible, fully integrated), or
  // kappa (dv . v)^2 / v_e on the element-mean divergence where the element's elastic
  // volumetric term is on the mean dilatation.
  constexpr int M = 3 * N;
  const core::Cell& c = mesh_.cells[e];
  Ce.setZero();
  const Incompressibility inc = settings_.incompressibility;
  const bool split = inc != Incompressibility::None || settings_.integration == Integration::SelectiveReduced;
  const double stiff = stiffeningFactor(e);
  const double mu = matrix_->shearModulus() * stiff;
  // The nominal penalty: a step may raise kappa_ for its augmented-Lagrangian iterations.
  const double kappa = inc == Incompressibility::None ? matrix_->bulkModulus() * stiff : kappa0_;
  Eigen::Matrix<double, N, 3> xe;
  for (int a = 0; a < N; ++a) xe.row(a) = x.segment<3>(3 * c.v[a]).transpose();
  Eigen::Matrix<double, N, N> GG = Eigen::Matrix<double, N, N>::Zero();  // sum w mu g_a . g_b
  Eigen::Matrix<double, M, 1> dv = Eigen::Matrix<double, M, 1>::Zero();
  double v = 0;
  for (const QP& q : qp_[e]) {
    const auto dN = q.dNdX.template topRows<N>();
    double J;
    const Eigen::Matrix3d F = checkedGradient<N>(e, xe, dN, J);
    const Eigen::Matrix<double, N, 3> g = dN * F.inverse();
    const double w = q.w0 * J;
    GG.noalias() += (w * mu) * g * g.transpose();
    Eigen::Matrix<double, M, 1> gflat;
    for (int a = 0; a < N; ++a) gflat.template segment<3>(3 * a) = g.row(a).transpose();
    // g_b g_a^T - 2/3 g_a g_b^T: block (a, b) = outer products of the flattened gradients.
    const Eigen::Matrix<double, M, M> outer = gflat * gflat.transpose();  // block (a,b) = g_a g_b^T
    for (int a = 0; a < N; ++a)
      for (int b = 0; b < N; ++b)
        Ce.template block<3, 3>(3 * a, 3 * b).noalias() +=
            (w * mu) * (outer.template block<3, 3>(3 * b, 3 * a) - (2.0 / 3.0) * outer.template block<3, 3>(3 * a, 3 * b));
    if (split) {
      dv += w * gflat;
      v += w;
    } else {
      Ce.noalias() += (w * kappa) * outer;
    }
  }
  for (int a = 0; a < N; ++a)
    for (int b = 0; b < N; ++b)
      for (int i = 0; i < 3; ++i) Ce(3 * a + i, 3 * b + i) += GG(a, b);
  if (split) Ce.noalias() += (kappa / v) * dv * dv.transpose();
}

void FeModel::checkPositions(const Vector& x) const {
  if (x.size() != numDofs()) throw InputError("FE model: position vector of size " + std::to_string(x.size()) + ", expected " + std::to_string(numDofs()));
}

// Calls body(e, N) with element e's node count N as a compile-time constant.
template <class Body>
void FeModel::dispatchElement(int e, Body&& body) const {
  switch (mesh_.cells[e].size()) {
    case 8: body(e, std::integral_constant<int, 8>{}); break;
    case 4: body(e, std::integral_constant<int, 4>{}); break;
    case 6: body(e, std::integral_constant<int, 6>{}); break;
    case 5: body(e, std::integral_constant<int, 5>{}); break;
    default: throw InputError("FE model: unsupported element size " + std::to_string(mesh_.cells[e].size()));
  }
}

// Checks x, zeroes the matrix on the global pattern, and calls body(e, N) for every element.
template <class Body>
void FeModel::forEachElement(const Vector& x, SparseMatrix* K, Body&& body) const {
  checkPositions(x);
  if (K) {
    if (K->nonZeros() != pattern_.nonZeros() || K->rows() != numDofs()) *K = pattern_;
    std::fill(K->valuePtr(), K->valuePtr() + K->nonZeros(), 0.0);
  }
  for (int e = 0; e < static_cast<int>(mesh_.cells.size()); ++e) dispatchElement(e, body);
}

void FeModel::assembleViscous(const Vector& x, SparseMatrix* C) const {
  forEachElement(x, C, [&](int e, auto n) {
    constexpr int N = decltype(n)::value;
    Eigen::Matrix<double, 3 * N, 3 * N> Ce;
    elementViscous<N>(e, x, Ce);
    scatterAdd(e, Ce.data(), 3 * N, C);
  });
}

double FeModel::assemble(const Vector& x, Vector* f, SparseMatrix* K) const {
  if (f) f->setZero(numDofs());
  const auto start = std::chrono::steady_clock::now();
  double energy = 0;
  forEachElement(x, K, [&](int e, auto n) { energy += assembleType<decltype(n)::value>(e, x, f, K); });
  ++assemblies_;
  assemblySeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return energy;
}

void FeModel::assembleElements(const Vector& x, const std::vector<int>& elements, Vector* f) const {
  checkPositions(x);
  f->setZero(numDofs());
  const auto start = std::chrono::steady_clock::now();
  for (int e : elements) {
    if (e < 0 || e >= static_cast<int>(mesh_.cells.size()))
      throw InputError("FE model: element " + std::to_string(e) + " is not in the mesh");
    dispatchElement(e, [&](int el, auto n) { assembleType<decltype(n)::value>(el, x, f, nullptr); });
  }
  assemblySeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void FeModel::addExtraVolumetricTangent(const Vector& x, double k, SparseMatrix* K) const {
  checkPositions(x);
  if (K->nonZeros() != pattern_.nonZeros() || K->rows() != numDofs())
    throw InputError("FE model: the tangent to add to is not on the model's pattern");
  if (settings_.incompressibility != Incompressibility::Hard || k == 0) return;
  for (int e = 0; e < static_cast<int>(mesh_.cells.size()); ++e)
    dispatchElement(e, [&](int el, auto n) {
      constexpr int N = decltype(n)::value;
      double v;
      Eigen::Matrix<double, 3 * N, 1> dv;
      volumeTerm<N>(el, x, v, dv, nullptr);
      const Eigen::Matrix<double, 3 * N, 3 * N> Ke = (k / restVolume_[el]) * dv * dv.transpose();
      scatterAdd(el, Ke.data(), 3 * N, K);
    });
}

double FeModel::elementVolume(int e, const Vector& x) const {
  const core::Cell& c = mesh_.cells[e];
  double v = 0;
  for (const QP& q : qp_[e]) {
    Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
    for (int a = 0; a < c.size(); ++a) F += x.segment<3>(3 * c.v[a]) * q.dNdX.row(a);
    const double J = F.determinant();
    if (!(J > 0)) throw InvertedElement(e, J);
    v += q.w0 * J;
  }
  return v;
}

std::vector<double> FeModel::volumeRatios(const Vector& x) const {
  std::vector<double> r(mesh_.cells.size());
  for (int e = 0; e < static_cast<int>(r.size()); ++e) r[e] = elementVolume(e, x) / restVolume_[e];
  return r;
}

double FeModel::volume(const Vector& x) const {
  double v = 0;
  for (int e = 0; e < static_cast<int>(mesh_.cells.size()); ++e) v += elementVolume(e, x);
  return v;
}

void FeModel::updatePressureMultipliers(const std::vector<double>& jb) {
  if (jb.size() != lambda_.size()) throw InputError("FE model: volume ratios for the wrong number of elements");
  for (std::size_t e = 0; e < jb.size(); ++e) lambda_[e] += kappa_ * (jb[e] - 1);
}

}  // namespace orosim::fem
