#include "acoustics/glottis.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "src/core/error.h"

namespace orosim::acoustics {

void GlottisParams::validate() const {
  const std::pair<const char*, double> positive[] = {
      {"m1", m1}, {"m2", m2}, {"k1", k1}, {"k2", k2}, {"kc", kc}, {"d1", d1}, {"d2", d2}, {"length", length},
      {"restArea1", restArea1}, {"restArea2", restArea2}, {"tension", tension}, {"density", density},
      {"viscosity", viscosity}};
  for (const auto& [name, v] : positive)
    if (!(v > 0) || !std::isfinite(v))
      throw InputError(std::string("glottis: parameter ") + name + " = " + std::to_string(v) + " (expected a positive finite value)");
  const std::pair<const char*, double> nonNegative[] = {
      {"etaK", etaK}, {"etaH", etaH}, {"contactFactor", contactFactor}, {"zetaOpen1", zetaOpen1},
      {"zetaOpen2", zetaOpen2}, {"zetaClosed1", zetaClosed1}, {"zetaClosed2", zetaClosed2},
      {"subglottalPressure", subglottalPressure}, {"onset", onset}};
  for (const auto& [name, v] : nonNegative)
    if (!(v >= 0) || !std::isfinite(v))
      throw InputError(std::string("glottis: parameter ") + name + " = " + std::to_string(v) + " (expected a finite value >= 0)");
}

TwoMassGlottis::TwoMassGlottis(const GlottisParams& p) : p_(p) {
  p_.validate();
  const double Q = p_.tension;
  m1_ = p_.m1 / Q;
  m2_ = p_.m2 / Q;
  k1_ = p_.k1 * Q;
  k2_ = p_.k2 * Q;
  kc_ = p_.kc * Q * Q;
}

double TwoMassGlottis::area1() const { return p_.restArea1 + 2 * p_.length * x1_; }
double TwoMassGlottis::area2() const { return p_.restArea2 + 2 * p_.length * x2_; }
double TwoMassGlottis::minArea() const { return std::max(0.0, std::min(area1(), area2())); }

double TwoMassGlottis::step(double dt, double ps, double p1, double tractArea, double extraInertance) {
  const double rho = p_.density, mu = p_.viscosity, lg = p_.length;
  const double A1 = area1(), A2 = area2();
  // Below this opening (1e-4 mm^2) the folds count as closed: Rv ~ 1/A^3 already chokes
  // the flow to nothing there, so the cut only avoids dividing by zero.
  constexpr double closedArea = 1e-10;
  const bool closed1 = A1 <= closedArea, closed2 = A2 <= closedArea;
  const double U0 = U_;
  double F1, F2;
  if (closed1 || closed2) {
    U_ = 0.0;
    // A closed lower mass sees Ps below and the tract pressure above; a closed upper mass
    // leaves the whole glottis at Ps (IF72).
    F1 = lg * p_.d1 * ps;
    F2 = lg * p_.d2 * (closed1 ? p1 : ps);
  } else {
    const double Rv1 = 12 * mu * lg * lg * p_.d1 / (A1 * A1 * A1), Rv2 = 12 * mu * lg * lg * p_.d2 / (A2 * A2 * A2);
    const double Lg1 = rho * p_.d1 / A1, Lg2 = rho * p_.d2 / A2;
    const double n = A2 / tractArea;
    // Kinetic (Bernoulli) terms: entrance contraction 0.37, the acceleration into the upper
    // mass and the partial recovery at the abrupt expansion into the tract.
    const double Kb = 0.5 * rho * (0.37 / (A1 * A1) + (1 - 2 * n * (1 - n)) / (A2 * A2));
    const double L = Lg1 + Lg2 + extraInertance;
    // Backward Euler in U: (L/dt)(U - U0) + R U + Kb U|U| = ps - p1, solved in closed form
    // for the root of the quadratic with the sign of the right-hand side.
    const double a = L / dt + Rv1 + Rv2, b = L / dt * U0 + ps - p1;
    U_ = std::copysign(2 * std::abs(b) / (a + std::sqrt(a * a + 4 * Kb * std::abs(b))), b);
    const double dU = (U_ - U0) / dt, UU = U_ * std::abs(U_);
    const double P11 = ps - 1.37 * 0.5 * rho * UU / (A1 * A1);
    const double P12 = P11 - Rv1 * U_ - Lg1 * dU;
    const double P21 = P12 - 0.5 * rho * UU * (1 / (A2 * A2) - 1 / (A1 * A1));
    const double P22 = P21 - Rv2 * U_ - Lg2 * dU;
    F1 = lg * p_.d1 * 0.5 * (P11 + P12);
    F2 = lg * p_.d2 * 0.5 * (P21 + P22);
  }
  // Springs: cubic stiffening; contact springs on the overlap when a mass has closed.
  auto spring = [&](double x, double k, double A0, bool closed) {
    double s = k * x * (1 + p_.etaK * x * x);
    if (closed) {
      const double y = x + A0 / (2 * lg);
      s += p_.contactFactor * k * y * (1 + p_.etaH * y * y);
    }
    return s;
  };
  const bool shut1 = A1 <= 0, shut2 = A2 <= 0;
  const double r1 = 2 * (shut1 ? p_.zetaClosed1 : p_.zetaOpen1) * std::sqrt(m1_ * k1_);
  const double r2 = 2 * (shut2 ? p_.zetaClosed2 : p_.zetaOpen2) * std::sqrt(m2_ * k2_);
  const double f1 = F1 - spring(x1_, k1_, p_.restArea1, shut1) - kc_ * (x1_ - x2_);
  const double f2 = F2 - spring(x2_, k2_, p_.restArea2, shut2) - kc_ * (x2_ - x1_);
  // m (v' - v)/dt = f - r v'  (implicit damping), then x += dt v'.
  v1_ = (m1_ / dt * v1_ + f1) / (m1_ / dt + r1);
  v2_ = (m2_ / dt * v2_ + f2) / (m2_ / dt + r2);
  x1_ += dt * v1_;
  x2_ += dt * v2_;
  return U_;
}

}  // namespace orosim::acoustics
