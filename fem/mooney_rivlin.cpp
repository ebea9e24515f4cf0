#include "fem/mooney_rivlin.h"

#include <cmath>
#include <string>

#include "fem/invariants.h"
#include "src/core/error.h"

namespace orosim::fem {

MooneyRivlin::MooneyRivlin(const Params& p) : p_(p), U_(p.volumetric, p.bulkModulus) {
  auto bad = [](const char* key, double v, const char* expected) {
    throw InputError(std::string("mooney-rivlin material: ") + key + " = " + std::to_string(v) + ", expected " +
                     expected);
  };
  if (!std::isfinite(p_.C10)) bad("C10", p_.C10, "a finite number in Pa");
  if (!std::isfinite(p_.C01)) bad("C01", p_.C01, "a finite number in Pa");
  if (!(p_.C10 + p_.C01 > 0)) bad("C10", p_.C10, "C10 + C01 > 0 (a positive shear modulus)");
  if (!(p_.C20 >= 0) || !std::isfinite(p_.C20)) bad("C20", p_.C20, "a non-negative number in Pa");
  if (!(p_.bulkModulus >= 0) || !std::isfinite(p_.bulkModulus))
    bad("bulk_modulus", p_.bulkModulus, "a non-negative bulk modulus in Pa");
}

void MooneyRivlin::evaluate(const Mat3& F, bool deviatoricOnly, MaterialResult& out) const {
  evaluate(Kinematics(F), deviatoricOnly, out);
}

void MooneyRivlin::evaluate(const Kinematics& k, bool deviatoricOnly, MaterialResult& out) const {
  const double x = k.I1bar - 3;
  InvariantDerivatives d;
  d.W1 = p_.C10 + 2 * p_.C20 * x;
  d.W2 = p_.C01;
  d.W11 = 2 * p_.C20;
  out.S.setZero();
  Mat6* D = out.tangent ? &out.D : nullptr;
  if (D) D->setZero();
  out.W = p_.C10 * x + p_.C01 * (k.I2bar - 3) + p_.C20 * x * x;
  if (deviatoricOnly || p_.bulkModulus == 0) {
    addIsochoricResponse(k, d, nullptr, out.S, D);
    return;
  }
  const VolumetricValue v = U_.evaluate(k.J);
  out.W += v.U;
  addIsochoricResponse(k, d, nullptr, out.S, D, v.dU, v.d2U);  // with p = U'(J)
}

std::unique_ptr<Material> MooneyRivlin::clone() const { return std::make_unique<MooneyRivlin>(*this); }

std::unique_ptr<Material> MooneyRivlin::scaled(double s) const {
  if (!(s > 0)) throw Error("MooneyRivlin::scaled: factor " + std::to_string(s) + " is not positive");
  Params q = p_;
  q.C10 *= s;
  q.C01 *= s;
  q.C20 *= s;
  q.bulkModulus *= s;
  return std::make_unique<MooneyRivlin>(q);
}

}  // namespace orosim::fem
