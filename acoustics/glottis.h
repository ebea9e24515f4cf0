// Two-mass model of the vocal folds after Ishizaka & Flanagan (1972), "Synthesis of voiced
// sounds from a two-mass model of the vocal cords", Bell Syst. Tech. J. 51(6):1233-1268.
//
// Each fold is two masses (m1 lower/inferior, m2 upper) moving laterally, x_i > 0 opening,
// with the folds symmetric, so the glottal areas are A_i = A0_i + 2 lg x_i. The masses sit on
// nonlinear springs s_i(x) = k_i x (1 + eta_k x^2), are joined by a coupling spring kc, and
// are damped with ratios zeta_i (r_i = 2 zeta_i sqrt(m_i k_i)). When a mass closes the glottis
// (A_i <= 0) the folds' contact adds a stiffer spring h_i = 3 k_i on the overlap,
// h_i y (1 + eta_h y^2) with y = x_i + A0_i / (2 lg), and the damping ratio rises (contact).
//
// The flow U through the glottis obeys (IF72, eqs. 1-6), from the subglottal pressure Ps to
// the pressure p1 at the tract input:
//   Ps - p1 = (Rv1 + Rv2) U + (Lg1 + Lg2) dU/dt + (rho/2) U|U| [1.37/A1^2 + (1 - 2 n (1 - n))/A2^2 - ...]
// with the entrance loss 0.37 (vena contracta), viscous resistances Rv_i = 12 mu lg^2 d_i / A_i^3,
// inertances Lg_i = rho d_i / A_i, the Bernoulli drop between the masses (rho/2) U^2
// (1/A2^2 - 1/A1^2) and the exit pressure recovery -(rho/2) U^2 2 n (1 - n) / A2^2, n = A2/A_tract.
// The masses are driven by the mean pressure over their faces, F_i = lg d_i (P_i,in + P_i,out)/2.
//
// Parameters (IF72 Table I, in SI; as collected in ../shared/REFERENCE-NOTES.md): m1 0.125 g,
// m2 0.025 g, d1 0.25 cm, d2 0.05 cm, k1 80 kdyn/cm, k2 8 kdyn/cm, kc 25 kdyn/cm,
// eta_k 100 cm^-2, eta_h 500 cm^-2, h_i = 3 k_i, lg 1.4 cm, rest areas 0.05 cm^2, damping
// ratios 0.2 / 0.6 open and 1.1 / 1.9 closed, subglottal pressure 8 cm H2O (800 Pa). The
// tension parameter Q scales m_i / Q, k_i Q and kc Q^2 (IF72's cord-tension factor, as in the
// reference notes), so f0 rises roughly in proportion to Q. With these parameters, 800 Pa
// and a uniform 17.5 cm tract, this implementation oscillates at about 163 Q Hz (163 Hz at
// IF72's nominal Q = 1); the default Q = 0.75 gives a male-like f0 of about 125 Hz.
#pragma once

namespace orosim::acoustics {

struct GlottisParams {
  double m1 = 0.125e-3, m2 = 0.025e-3;        // kg
  double k1 = 80.0, k2 = 8.0, kc = 25.0;      // N/m
  double d1 = 2.5e-3, d2 = 0.5e-3;            // m, thickness of each mass along the flow
  double length = 1.4e-2;                     // m, glottal length lg
  double restArea1 = 5e-6, restArea2 = 5e-6;  // m^2 (0.05 cm^2)
  double etaK = 1e6, etaH = 5e6;              // m^-2, cubic spring terms (100 and 500 cm^-2)
  double contactFactor = 3.0;                 // h_i = contactFactor k_i
  double zetaOpen1 = 0.2, zetaOpen2 = 0.6, zetaClosed1 = 1.1, zetaClosed2 = 1.9;
  double tension = 0.75;                      // Q (see above)
  double subglottalPressure = 800.0;          // Pa (used by callers that take a constant Ps)
  double onset = 0.01;                        // s, raised-cosine ramp of a constant Ps from 0
  double density = 1.14, viscosity = 1.86e-5;  // air, kg/m^3 and Pa s
  // Throws InputError naming the parameter when one is not positive/finite.
  void validate() const;
};

// State and time stepping of the two-mass model. The flow is solved implicitly each step
// (its resistance, inertance and Bernoulli terms, given the tract pressure), the masses by
// semi-implicit Euler (velocities with implicit damping, then positions), which keeps the
// coupled system stable at the solver's step even when the glottis closes (Rv ~ 1/A^3).
class TwoMassGlottis {
 public:
  explicit TwoMassGlottis(const GlottisParams& p = {});

  // Advances by dt from the current state with subglottal pressure ps and the pressure p1 at
  // the tract input (Pa). `tractArea` is the first tract section's area (exit pressure
  // recovery); `extraInertance` (kg/m^4) is the inertance between the glottal exit and the
  // point where p1 is taken (the solver's half cell), solved together with the glottis'.
  // Returns the new glottal flow (m^3/s).
  double step(double dt, double ps, double p1, double tractArea, double extraInertance = 0.0);

  double flow() const { return U_; }
  double x1() const { return x1_; }
  double x2() const { return x2_; }
  double area1() const;  // m^2, negative when the folds overlap
  double area2() const;
  double minArea() const;  // max(0, min(A1, A2)): the flow-limiting opening
  const GlottisParams& params() const { return p_; }

 private:
  GlottisParams p_;
  double m1_, m2_, k1_, k2_, kc_;  // tension-scaled
  double x1_ = 0, x2_ = 0, v1_ = 0, v2_ = 0, U_ = 0;
};

}  // namespace orosim::acoustics
