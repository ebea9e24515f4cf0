#include "fem/invariants.h"

#include <Eigen/LU>
#include <cmath>
#include <string>

#include "src/core/error.h"

namespace orosim::fem {

// Default Kinematics-based evaluations: materials that do not share kinematics fall back to F.
void Material::evaluate(const Kinematics& k, bool deviatoricOnly, MaterialResult& out) const {
  evaluate(k.F, deviatoricOnly, out);
}
void FibreMaterial::evaluate(const Kinematics& k, const Vec3& a0, double activation, MaterialResult& out) const {
  evaluate(k.F, a0, activation, out);
}

Mat6 symmetricIdentityVoigt() {
  Mat6 I = Mat6::Zero();
  I.diagonal() << 1, 1, 1, 0.5, 0.5, 0.5;
  return I;
}

void addSymmetrisedProduct(Mat6& D, double c, const Mat3& A) {
  const double a00 = A(0, 0), a11 = A(1, 1), a22 = A(2, 2), a01 = A(0, 1), a12 = A(1, 2), a02 = A(0, 2);
  const double h = 0.5 * c;
  // D_pq = c/2 (A_ik A_jl + A_il A_jk) for Voigt pairs p = (i,j), q = (k,l).
  D(0, 0) += c * a00 * a00;
  D(1, 1) += c * a11 * a11;
  D(2, 2) += c * a22 * a22;
  D(3, 3) += h * (a00 * a11 + a01 * a01);
  D(4, 4) += h * (a11 * a22 + a12 * a12);
  D(5, 5) += h * (a00 * a22 + a02 * a02);
  auto sym = [&D](int p, int q, double v) {
    D(p, q) += v;
    D(q, p) += v;
  };
  sym(0, 1, c * a01 * a01);
  sym(0, 2, c * a02 * a02);
  sym(0, 3, c * a00 * a01);
  sym(0, 4, c * a01 * a02);
  sym(0, 5, c * a00 * a02);
  sym(1, 2, c * a12 * a12);
  sym(1, 3, c * a01 * a11);
  sym(1, 4, c * a11 * a12);
  sym(1, 5, c * a01 * a12);
  sym(2, 3, c * a02 * a12);
  sym(2, 4, c * a12 * a22);
  sym(2, 5, c * a02 * a22);
  sym(3, 4, h * (a01 * a12 + a02 * a11));
  sym(3, 5, h * (a00 * a12 + a02 * a01));
  sym(4, 5, h * (a01 * a22 + a12 * a02));
}

Kinematics::Kinematics(const Mat3& F_) : F(F_) {
  J = F.determinant();
  if (!(J > 0) || !std::isfinite(J))
    throw NumericalError("hyperelastic material: det F = " + std::to_string(J) +
                         " (inverted or degenerate element)");
  const double c00 = F.col(0).squaredNorm(), c11 = F.col(1).squaredNorm(), c22 = F.col(2).squaredNorm();
  const double c01 = F.col(0).dot(F.col(1)), c12 = F.col(1).dot(F.col(2)), c02 = F.col(0).dot(F.col(2));
  C << c00, c01, c02, c01, c11, c12, c02, c12, c22;
  // C^-1 = cof(C) / det C, det C = J^2.
  const double r = 1.0 / (J * J);
  const double i00 = (c11 * c22 - c12 * c12) * r, i11 = (c00 * c22 - c02 * c02) * r,
               i22 = (c00 * c11 - c01 * c01) * r, i01 = (c02 * c12 - c01 * c22) * r,
               i12 = (c01 * c02 - c00 * c12) * r, i02 = (c01 * c12 - c02 * c11) * r;
  Cinv << i00, i01, i02, i01, i11, i12, i02, i12, i22;
  Cv << c00, c11, c22, c01, c12, c02;
  Civ << i00, i11, i22, i01, i12, i02;
  I1 = c00 + c11 + c22;
  I2 = c00 * c11 + c11 * c22 + c00 * c22 - c01 * c01 - c12 * c12 - c02 * c02;
  Jm23 = 1.0 / std::cbrt(J * J);
  Jm43 = Jm23 * Jm23;
  I1bar = Jm23 * I1;
  I2bar = Jm43 * I2;
}

namespace {
// D += B M B^T over the n active columns of the basis {I, C^-1, C, A0}.
template <int N>
void assemble(const Vec6* basis, const int* active, const Eigen::Matrix4d& M4, Mat6& D) {
  Eigen::Matrix<double, 6, N> B;
  Eigen::Matrix<double, N, N> M;
  for (int i = 0; i < N; ++i) {
    B.col(i) = basis[active[i]];
    for (int j = 0; j < N; ++j) M(i, j) = M4(active[i], active[j]);
  }
  const Eigen::Matrix<double, 6, N> BM = B * M;
  D.noalias() += BM * B.transpose();
}
}  // namespace

void addIsochoricResponse(const Kinematics& k, const InvariantDerivatives& d, const Vec3* a0, Mat3& S,
                          Mat6* Dp, double p, double dpdJ) {
  const bool has4 = a0 && (d.W4 != 0 || d.W44 != 0 || d.W14 != 0 || d.W24 != 0);
  // Coordinates in the basis {I, C^-1, C, A0} (Voigt) of the invariant gradients:
  //   dI1bar/dC = g1, dI2bar/dC = g2, dI4bar/dC = g4.
  using V4 = Eigen::Vector4d;
  using M4 = Eigen::Matrix4d;
  const double I4bar = has4 ? k.I4bar(*a0) : 0;
  const double W1 = d.W1, W2 = d.W2, W4 = has4 ? d.W4 : 0;
  const V4 g1(k.Jm23, -k.I1bar / 3, 0, 0);
  const V4 g2(k.Jm43 * k.I1, -2.0 / 3.0 * k.I2bar, -k.Jm43, 0);
  const V4 g4(0, -I4bar / 3, 0, k.Jm23);
  const double pJ = p * k.J;

  V4 s = 2 * W1 * g1 + 2 * W2 * g2 + 2 * W4 * g4;
  s[1] += pJ;
  // S = s_0 I + s_1 C^-1 + s_2 C + s_3 A0 (the same expression whether D is wanted or not).
  if (s[0] != 0) S.diagonal().array() += s[0];
  if (s[1] != 0) S += s[1] * k.Cinv;
  if (s[2] != 0) S += s[2] * k.C;
  if (has4 && s[3] != 0) S += s[3] * (*a0) * a0->transpose();
  if (!Dp) return;
  Mat6& D = *Dp;

  // 4 sum_ij W_ij g_i g_j^T
  M4 M = (4 * d.W11) * g1 * g1.transpose() + (4 * d.W22) * g2 * g2.transpose();
  if (d.W12 != 0) M += (4 * d.W12) * (g1 * g2.transpose() + g2 * g1.transpose());
  if (has4) {
    M += (4 * d.W44) * g4 * g4.transpose();
    if (d.W14 != 0) M += (4 * d.W14) * (g1 * g4.transpose() + g4 * g1.transpose());
    if (d.W24 != 0) M += (4 * d.W24) * (g2 * g4.transpose() + g4 * g2.transpose());
  }
  // 4 sum_i W_i d2Ii/dC2 = X (x) C^-1 + C^-1 (x) X + a C^-1 (x) C^-1 + b C^-1 (.) C^-1
  //                       + 4 W2 J^(-4/3) (I (x) I - Isym), X = -4/3 (W1 J^-2/3 I
  //                       + 2 W2 J^(-4/3) (I1 I - C) + W4 J^(-2/3) A0)
  const V4 X = (-4.0 / 3.0) * V4(W1 * k.Jm23 + 2 * W2 * k.Jm43 * k.I1, 0, -2 * W2 * k.Jm43, W4 * k.Jm23);
  const double a = 4.0 / 9.0 * (W1 * k.I1bar + 4 * W2 * k.I2bar + W4 * I4bar);
  const double b = 4.0 / 3.0 * (W1 * k.I1bar + 2 * W2 * k.I2bar + W4 * I4bar);
  M.col(1) += X;
  M.row(1) += X.transpose();
  M(1, 1) += a + pJ + k.J * k.J * dpdJ;
  M(0, 0) += 4 * W2 * k.Jm43;

  // Only the basis vectors that carry a coefficient enter the product (a pure fibre term
  // needs {C^-1, A0}, Mooney-Rivlin without C01 needs {I, C^-1}).
  Vec6 basis[4];
  basis[0] << 1, 1, 1, 0, 0, 0;
  basis[1] = k.Civ;
  basis[2] = k.Cv;
  if (has4) {
    const Vec3& v = *a0;
    basis[3] << v[0] * v[0], v[1] * v[1], v[2] * v[2], v[0] * v[1], v[1] * v[2], v[0] * v[2];
  }
  int active[4], n = 0;
  for (int c = 0; c < (has4 ? 4 : 3); ++c)
    if (M.row(c).cwiseAbs().maxCoeff() != 0) active[n++] = c;
  switch (n) {
    case 1: assemble<1>(basis, active, M, D); break;
    case 2: assemble<2>(basis, active, M, D); break;
    case 3: assemble<3>(basis, active, M, D); break;
    case 4: assemble<4>(basis, active, M, D); break;
    default: break;
  }
  addSymmetrisedProduct(D, b - 2 * pJ, k.Cinv);
  if (W2 != 0) D.diagonal() -= (4 * W2 * k.Jm43) * Vec6(1, 1, 1, 0.5, 0.5, 0.5);
}

}  // namespace orosim::fem
