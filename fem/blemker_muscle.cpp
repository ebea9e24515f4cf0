#include "fem/blemker_muscle.h"

#include <cmath>
#include <string>

#include "fem/invariants.h"
#include "src/core/error.h"

namespace orosim::fem {

namespace {
// Integral of fa over the three branches, from 0.4 to each breakpoint.
constexpr double kFA06 = 3 * 0.2 * 0.2 * 0.2;                                  // at 0.6
constexpr double kFA14 = kFA06 + 0.8 - 4.0 / 3.0 * (0.4 * 0.4 * 0.4 * 2);       // at 1.4
constexpr double kFA16 = kFA14 + 3 * 0.2 * 0.2 * 0.2;                          // at 1.6
}  // namespace

BlemkerMuscle::BlemkerMuscle(const Params& p) : p_(p) {
  auto check = [](const char* key, double v, bool ok, const char* expected) {
    if (!ok || !std::isfinite(v))
      throw InputError(std::string("blemker muscle material: ") + key + " = " + std::to_string(v) + ", expected " +
                       expected);
  };
  check("sigma_max", p_.sigmaMax, p_.sigmaMax >= 0, "a non-negative stress in Pa");
  check("lambda_opt", p_.lambdaOpt, p_.lambdaOpt > 0, "a positive stretch");
  check("lambda_max", p_.lambdaMax, p_.lambdaMax > p_.lambdaOpt, "a stretch greater than lambda_opt");
  check("P1", p_.P1, p_.P1 >= 0, "a non-negative number");
  check("P2", p_.P2, p_.P2 > 0, "a positive number");
  check("stiffening", p_.stiffening, p_.stiffening >= 0, "a non-negative number");
  tMax_ = p_.lambdaMax / p_.lambdaOpt;
  const double e = std::exp(p_.P2 * (tMax_ - 1));
  fpMax_ = p_.P1 * (e - 1);
  dfpMax_ = p_.P1 * p_.P2 * e;
  FPMax_ = p_.P1 * ((e - 1) / p_.P2 - (tMax_ - 1));
}

double BlemkerMuscle::activeCurve(double t, double* slope) {
  double f = 0, df = 0;
  if (t < 0.4 || t > 1.6) {
    // zero band
  } else if (t <= 0.6) {
    f = 9 * (t - 0.4) * (t - 0.4);
    df = 18 * (t - 0.4);
  } else if (t < 1.4) {
    f = 1 - 4 * (t - 1) * (t - 1);
    df = -8 * (t - 1);
  } else {
    f = 9 * (t - 1.6) * (t - 1.6);
    df = 18 * (t - 1.6);
  }
  if (slope) *slope = df;
  return f;
}

double BlemkerMuscle::activeIntegral(double t) {
  if (t < 0.4) return 0;
  if (t <= 0.6) return 3 * (t - 0.4) * (t - 0.4) * (t - 0.4);
  if (t < 1.4) return kFA06 + (t - 0.6) - 4.0 / 3.0 * ((t - 1) * (t - 1) * (t - 1) + 0.064);
  if (t <= 1.6) return kFA14 + 3 * ((t - 1.6) * (t - 1.6) * (t - 1.6) + 0.008);
  return kFA16;
}

double BlemkerMuscle::passiveCurve(double t, double* slope) const {
  double f = 0, df = 0;
  if (t <= 1) {
    // slack
  } else if (t <= tMax_) {
    const double e = std::exp(p_.P2 * (t - 1));
    f = p_.P1 * (e - 1);
    df = p_.P1 * p_.P2 * e;
  } else {
    f = fpMax_ + dfpMax_ * (t - tMax_);
    df = dfpMax_;
  }
  if (slope) *slope = df;
  return f;
}

double BlemkerMuscle::passiveIntegral(double t) const {
  if (t <= 1) return 0;
  if (t <= tMax_) return p_.P1 * ((std::exp(p_.P2 * (t - 1)) - 1) / p_.P2 - (t - 1));
  const double d = t - tMax_;
  return FPMax_ + fpMax_ * d + 0.5 * dfpMax_ * d * d;
}

BlemkerMuscle::FibreForce BlemkerMuscle::fibreForce(double lb, double a) const {
  const double t = lb / p_.lambdaOpt;
  double dfa, dfp;
  const double fa = activeCurve(t, &dfa);
  const double fp = passiveCurve(t, &dfp);
  const double s = p_.sigmaMax;
  FibreForce r;
  r.fd = s * (a * fa + fp) / p_.lambdaOpt;
  r.dfd = s * (a * dfa + dfp) / (p_.lambdaOpt * p_.lambdaOpt);
  r.W = s * (a * activeIntegral(t) + passiveIntegral(t));
  return r;
}

void BlemkerMuscle::evaluate(const Mat3& F, const Vec3& a0, double activation, MaterialResult& out) const {
  evaluate(Kinematics(F), a0, activation, out);
}

void BlemkerMuscle::evaluate(const Kinematics& k, const Vec3& a0, double activation, MaterialResult& out) const {
  const double lb = std::sqrt(k.I4bar(a0));
  const FibreForce f = fibreForce(lb, activation);
  out.W += f.W;
  if (f.fd == 0 && f.dfd == 0) return;
  // W_f as a function of I4bar = lb^2: dW/dI4bar = fd / (2 lb),
  // d2W/dI4bar2 = (dfd lb - fd) / (4 lb^3).
  InvariantDerivatives d;
  d.W4 = 0.5 * f.fd / lb;
  d.W44 = 0.25 * (f.dfd * lb - f.fd) / (lb * lb * lb);
  addIsochoricResponse(k, d, &a0, out.S, out.tangent ? &out.D : nullptr);
}

std::unique_ptr<FibreMaterial> BlemkerMuscle::clone() const { return std::make_unique<BlemkerMuscle>(*this); }

}  // namespace orosim::fem
