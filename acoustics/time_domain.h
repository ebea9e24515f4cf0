// Time-domain 1D acoustics of the vocal tract: a staggered-grid solver of the linearised
// equations for volume velocity U (at section boundaries) and pressure p (at section
// centres) in a tube of varying area, leapfrog in time,
//   rho dU/dt = -A dp/dx - r U,    dp/dt = -(rho c^2 / A) dU/dx,
// driven by a glottal volume-velocity source at the closed end and loaded at the lips by the
// parallel R-L radiation impedance. The radiated pressure is proportional to dU_lips/dt.
#pragma once
#include <functional>
#include <vector>

#include "acoustics/glottis.h"
#include "acoustics/tube.h"

namespace orosim::acoustics {

struct TimeDomainOptions {
  double sampleRate = 44100.0;  // output rate, Hz
  int oversample = 4;           // solver steps per output sample (the grid follows the stability limit)
  double soundSpeed = 350.0, density = 1.14;
  double viscousDamping = 0.0;  // r / rho in 1/s (uniform resistive loss), 0 = lossless
  bool radiation = true;  // false: ideal open end (pressure release at the lips)
};

struct TimeDomainResult {
  double sampleRate;
  std::vector<double> lipFlow;    // m^3/s at each output sample
  std::vector<double> radiated;   // dU_lips/dt (proportional to the far-field pressure)
  int sections;                   // grid cells used
};

// Simulates `duration` seconds with the glottal flow u_g(t) (m^3/s). The output is sampled
// from the finer solver grid without filtering: the source must be band-limited below half
// the output rate (glottal flow is), or the tube's high modes alias into the output.
TimeDomainResult simulateTube(const AreaFunction& a, const std::function<double(double)>& glottalFlow, double duration,
                              const TimeDomainOptions& o = {});

// Rosenberg (1971) glottal pulse train: f0 Hz, peak flow, opening and closing fractions.
double rosenbergFlow(double t, double f0, double peak = 3e-4, double open = 0.4, double close = 0.16);

// |H(f)| of a sampled impulse response by direct evaluation (Goertzel) on a frequency grid.
std::vector<double> magnitudeSpectrum(const std::vector<double>& x, double sampleRate, const std::vector<double>& freqs);

// ---------------------------------------------------------------------------------------
// Speech synthesis: the same staggered grid on non-uniform cells, with a time-varying area
// function, yielding walls, the lip radiation load and either a prescribed glottal flow or
// the two-mass glottis (acoustics/glottis.h) driven by the subglottal pressure.
//
// Each section k of the area function is cut into n_k equal cells (n_k = ceil(l_k / maxCell)).
// Cell i holds the pressure p_i and has the acoustic compliance C_i = A_i dx_i / (rho c^2);
// boundary j between cells j-1 and j holds the volume velocity U_j and has the inertance
// L_j = rho (dx_{j-1} / 2A_{j-1} + dx_j / 2A_j) (the two half cells in series). Then
//   L_j dU_j/dt = p_{j-1} - p_j - L_j r U_j                 (r: uniform loss rate, 1/s)
//   C_i dp_i/dt = U_i - U_{i+1} - S_i dx_i w_i             (S_i = 2 sqrt(pi A_i), the perimeter)
//   M dw_i/dt = p_i - B w_i - K y_i,  dy_i/dt = w_i         (yielding wall per unit area)
// leapfrog in time (U and w at half steps, implicit in their damping). Boundary 0 is the
// glottal flow, boundary N the lips: half a cell of inertance in series with the parallel
// R-L radiation load (R = 128 rho c / (9 pi^2 A), L = 8 rho / (3 pi sqrt(pi A))) or, without
// radiation, an ideal open end. This is the lumped transmission line whose continuum limit
// are the chain matrices of tube.h with TubeOptions{lossRate, yieldingWalls, radiation}.
//
// The time step dt = 1 / (M fs) with an integer oversampling M >= minOversample such that
// c dt <= courant dx for the shortest cell and dt is below the leapfrog limit 2 / omega_max
// of the ladder (Gershgorin bound over every frame). The radiated pressure is decimated from
// the internal rate to fs by a linear-phase Kaiser FIR (resample.h), so no tube mode above
// fs/2 aliases into the audio.

// The area function over time, glottis first: a static shape, frames at increasing times
// (linearly interpolated, held before the first and after the last) or a function of time
// (its section count and lengths must not change).
class TractShape {
 public:
  TractShape(const AreaFunction& a);  // NOLINT: a static shape converts implicitly
  TractShape(std::vector<double> times, std::vector<AreaFunction> frames);
  TractShape(std::function<AreaFunction(double)> shape);

  std::size_t sections() const { return sections_; }
  bool isStatic() const { return frames_.size() == 1 && !fn_; }
  bool isFunction() const { return static_cast<bool>(fn_); }
  const std::vector<double>& times() const { return times_; }
  const std::vector<AreaFunction>& frames() const { return frames_; }
  // The shape at time t (s) into `out` (resized as needed).
  void at(double t, AreaFunction& out) const;
  AreaFunction at(double t) const;
  // Longest length of each section over the frames (the function form: at t = 0).
  std::vector<double> maxLengths() const;

 private:
  std::vector<double> times_;
  std::vector<AreaFunction> frames_;
  std::function<AreaFunction(double)> fn_;
  std::size_t sections_ = 0;
};

struct SpeechOptions {
  double sampleRate = 44100.0;  // output rate, Hz
  double soundSpeed = 350.0, density = 1.14;
  double lossRate = 0.0;        // 1/s, as TubeOptions::lossRate
  bool yieldingWalls = false;   // wall mass, resistance, stiffness per unit area as tube.h
  double wallMass = 15.0, wallResistance = 1.6e4, wallStiffness = 3.0e6;
  bool radiation = true;
  double maxCellLength = 5e-3;  // m: sections longer than this are split
  double courant = 0.9;         // c dt <= courant * shortest cell
  int minOversample = 2;        // internal steps per output sample at least
  double listenerDistance = 1.0;  // m: radiated pressure rho / (4 pi r) dU_lips/dt
  // The frequency-domain options with the same physics (for formants()).
  TubeOptions tubeOptions() const;
  // The physics `orosim acoustics` and `orosim run` use (docs/acoustics.md): wall losses
  // 100 / s, yielding walls and lip radiation.
  static SpeechOptions standard();
};

struct SpeechResult {
  double sampleRate = 0, internalRate = 0;
  int oversample = 0, cells = 0;
  std::vector<double> pressure;     // Pa at listenerDistance, band-limited to sampleRate
  std::vector<double> lipFlow;      // m^3/s
  std::vector<double> glottalFlow;  // m^3/s
  std::vector<double> glottalArea;  // m^2 (the flow-limiting opening; empty for a prescribed flow)
};

// The two-mass glottis driven by the subglottal pressure ps(t) (Pa); without a function, the
// constant g.subglottalPressure switched on over g.onset seconds (raised cosine).
SpeechResult synthesizeVoiced(const TractShape& tract, const GlottisParams& g, double duration, const SpeechOptions& o = {},
                              const std::function<double(double)>& subglottalPressure = {});
// A prescribed glottal volume velocity u_g(t) (m^3/s), e.g. rosenbergFlow.
SpeechResult synthesizeFromFlow(const TractShape& tract, const std::function<double(double)>& glottalFlow, double duration,
                                const SpeechOptions& o = {});

}  // namespace orosim::acoustics
