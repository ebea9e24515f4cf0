// Constitutive interface of the FE subsystem (total-Lagrangian setting).
//
// A material maps the deformation gradient F to the second Piola-Kirchhoff stress S, the
// material tangent D = dS/dE (E = (C - I)/2, C = F^T F) and the strain-energy density W per
// unit reference volume. Every hyperelastic material here satisfies S = 2 dW/dC exactly, so D
// is symmetric.
//
// Voigt order: xx, yy, zz, xy, yz, xz. Strain-like vectors use engineering shear (2 E_xy);
// stress-like vectors do not. D maps engineering strain increments to stress increments:
// dS_voigt = D * dE_voigt.
//
// Evaluations are allocation-free (fixed-size Eigen only) and const, so one material object
// can be shared by all elements and threads.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>

namespace orosim::fem {

struct Kinematics;  // fem/invariants.h: C, C^-1, J and the invariants of one F

using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct MaterialResult {
  Mat3 S;    // second Piola-Kirchhoff stress, Pa
  Mat6 D;    // dS/dE in Voigt form, symmetric, Pa
  double W;  // strain energy per unit reference volume, J/m^3
  // Input: false asks for S and W only (a force-only assembly); D is then left unspecified.
  // S and W are the same either way.
  bool tangent = true;
  void setZero() {
    S.setZero();
    D.setZero();
    W = 0;
  }
};

// Base (matrix) material: depends on F only. Results OVERWRITE `out`.
class Material {
 public:
  virtual ~Material() = default;
  // deviatoricOnly == false: the full (compressible) response.
  // deviatoricOnly == true: the isochoric part only, W(C-bar) with C-bar = J^(-2/3) C, for use
  // with a separate volumetric / mixed-pressure term that the element adds (fem/volumetric.h).
  // Requires det F > 0 except for the full St Venant-Kirchhoff response; throws
  // orosim::NumericalError for an inverted or degenerate F.
  virtual void evaluate(const Mat3& F, bool deviatoricOnly, MaterialResult& out) const = 0;
  // The same from kinematics already computed for F (Kinematics k(F)), so that the matrix
  // and the fibre material share them at a quadrature point. The default calls evaluate(k.F).
  // (A subclass overriding only one overload should add `using Material::evaluate;`.)
  virtual void evaluate(const Kinematics& k, bool deviatoricOnly, MaterialResult& out) const;
  // Small-strain shear modulus mu (for time-step and penalty scaling), Pa.
  virtual double shearModulus() const = 0;
  // Small-strain bulk modulus of the full response (0 when the material has no volumetric
  // term), Pa.
  virtual double bulkModulus() const = 0;
  // "linear", "neo-hookean" or "mooney-rivlin" (the model-file type names).
  virtual const char* typeName() const = 0;
  virtual std::unique_ptr<Material> clone() const = 0;
  // A copy with every modulus multiplied by s > 0 (activation stiffening 1 + k a). Every
  // material here is linear in its moduli, so scaled(s)->evaluate(...) gives exactly s times
  // the S, D and W of evaluate(...): an element may equally scale the results itself.
  virtual std::unique_ptr<Material> scaled(double s) const = 0;
};

// Fibre (muscle) material: active + passive along-fibre stress added to the matrix material.
// It is isochoric by construction (it depends on C-bar only), so it is used unchanged with
// both the full and the deviatoric matrix response.
class FibreMaterial {
 public:
  virtual ~FibreMaterial() = default;
  // ADDS the fibre contribution to out.S, out.D and out.W (call after the matrix material's
  // evaluate, which overwrites). a0 is the unit fibre direction in the reference
  // configuration; activation is the (normally 0..1) activation level. Adds no stress and no
  // tangent when the fibre stretch is in the zero region. Requires det F > 0.
  virtual void evaluate(const Mat3& F, const Vec3& a0, double activation, MaterialResult& out) const = 0;
  // The same from precomputed kinematics of F; the default calls evaluate(k.F, ...).
  virtual void evaluate(const Kinematics& k, const Vec3& a0, double activation, MaterialResult& out) const;
  // Matrix stiffening factor k: the element scales the matrix material by (1 + k a).
  virtual double stiffening() const = 0;
  virtual const char* typeName() const = 0;  // "blemker"
  virtual std::unique_ptr<FibreMaterial> clone() const = 0;
};

}  // namespace orosim::fem
