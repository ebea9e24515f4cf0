// Shared machinery for invariant-based hyperelastic materials with the isochoric split.
//
// For W = W(I1bar, I2bar, I4bar) with I1bar = J^(-2/3) tr C, I2bar = J^(-4/3) I2(C),
// I4bar = J^(-2/3) a0.C a0 (a0 a unit reference direction), the stress and tangent are
//   S = 2 sum_i W_i dIi/dC,   D = 4 sum_ij W_ij dIi/dC (x) dIj/dC + 4 sum_i W_i d2Ii/dC2,
// with (Holzapfel, Nonlinear Solid Mechanics, 6.5)
//   dI1bar/dC = J^(-2/3) (I - I1/3 C^-1)
//   dI2bar/dC = J^(-4/3) (I1 I - C - 2/3 I2 C^-1)
//   dI4bar/dC = J^(-2/3) (A0 - I4/3 C^-1),  A0 = a0 a0^T
// and second derivatives built from C^-1 (x) C^-1, C^-1 (.) C^-1 (the symmetrised product
// (A (.) A)_ijkl = (A_ik A_jl + A_il A_jk) / 2, equal to -dC^-1/dC), I (x) I and the
// symmetric identity. Every rank-one part lies in the span of the Voigt vectors
// {I, C^-1, C, A0}, so D is assembled as B M B^T (B = 6x4 basis, M = 4x4 coefficients) plus
// the C^-1 (.) C^-1 and symmetric-identity parts. Everything is fixed-size; nothing allocates.
#pragma once
#include "fem/material.h"

namespace orosim::fem {

// Voigt index pairs (xx, yy, zz, xy, yz, xz).
inline constexpr int kVoigtI[6] = {0, 1, 2, 0, 1, 0};
inline constexpr int kVoigtJ[6] = {0, 1, 2, 1, 2, 2};

// Symmetric tensor <-> stress-like Voigt vector (no factor 2 on shear).
inline Vec6 toVoigt(const Mat3& A) {
  Vec6 v;
  v << A(0, 0), A(1, 1), A(2, 2), A(0, 1), A(1, 2), A(0, 2);
  return v;
}
inline Mat3 fromVoigt(const Vec6& v) {
  Mat3 A;
  A << v[0], v[3], v[5], v[3], v[1], v[4], v[5], v[4], v[2];
  return A;
}
// Voigt matrix of the symmetric identity tensor: diag(1, 1, 1, 1/2, 1/2, 1/2).
Mat6 symmetricIdentityVoigt();
// D += c (A (.) A) for a symmetric A (A = C^-1 gives c times -dC^-1/dC).
void addSymmetrisedProduct(Mat6& D, double c, const Mat3& A);

// Kinematic quantities of F shared by the isochoric-split materials; compute once per
// quadrature point and pass to Material::evaluate and FibreMaterial::evaluate. Throws
// orosim::NumericalError when det F <= 0 (inverted or degenerate element).
struct Kinematics {
  explicit Kinematics(const Mat3& F);
  Mat3 F;
  Mat3 C, Cinv;
  Vec6 Cv, Civ;  // stress-like Voigt forms of C and C^-1
  double J;      // det F
  double I1, I2;
  double Jm23, Jm43;  // J^(-2/3), J^(-4/3)
  double I1bar, I2bar;
  double I4bar(const Vec3& a0) const { return Jm23 * a0.dot(C * a0); }
};

// First and second partial derivatives of W(I1bar, I2bar, I4bar); unused ones stay zero.
struct InvariantDerivatives {
  double W1 = 0, W2 = 0, W4 = 0;
  double W11 = 0, W22 = 0, W44 = 0, W12 = 0, W14 = 0, W24 = 0;
};

// ADDS the isochoric S and D of W(I1bar, I2bar, I4bar) to S and D, together with (optional)
// the volumetric terms of a pressure p that varies with J as dp/dJ (see fem/volumetric.h):
//   S += p J C^-1,  D += (p J + J^2 dp/dJ) C^-1 (x) C^-1 - 2 p J C^-1 (.) C^-1.
// a0 (unit) is required only when an I4bar derivative is non-zero. W itself is the caller's.
void addIsochoricResponse(const Kinematics& k, const InvariantDerivatives& d, const Vec3* a0, Mat3& S,
                          Mat6* D, double p = 0, double dpdJ = 0);  // D == nullptr: S only
inline void addIsochoricResponse(const Kinematics& k, const InvariantDerivatives& d, const Vec3* a0, Mat3& S, Mat6& D,
                                 double p = 0, double dpdJ = 0) {
  addIsochoricResponse(k, d, a0, S, &D, p, dpdJ);
}

}  // namespace orosim::fem
