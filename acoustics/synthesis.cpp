// Speech synthesis on the non-uniform staggered grid (declared in time_domain.h; the grid
// equations and the time-step rule are described there).
#include <algorithm>
#include <cmath>
#include <string>

#include "acoustics/resample.h"
#include "acoustics/time_domain.h"
#include "src/core/error.h"

namespace orosim::acoustics {

// ---------------------------------------------------------------------------------------
// TractShape

TractShape::TractShape(const AreaFunction& a) : times_{0.0}, frames_{a}, sections_(a.area.size()) {
  a.validate("area function");
}

TractShape::TractShape(std::vector<double> times, std::vector<AreaFunction> frames)
    : times_(std::move(times)), frames_(std::move(frames)) {
  if (frames_.empty() || frames_.size() != times_.size())
    throw InputError("tract shape: " + std::to_string(times_.size()) + " times and " + std::to_string(frames_.size()) +
                     " frames (expected the same, non-zero number)");
  sections_ = frames_.front().area.size();
  for (std::size_t f = 0; f < frames_.size(); ++f) {
    const std::string what = "tract shape frame " + std::to_string(f);
    frames_[f].validate(what.c_str());
    if (frames_[f].area.size() != sections_)
      throw InputError(what + ": " + std::to_string(frames_[f].area.size()) + " sections (expected " +
                       std::to_string(sections_) + " as in frame 0)");
    if (!std::isfinite(times_[f]) || (f > 0 && !(times_[f] > times_[f - 1])))
      throw InputError(what + ": time " + std::to_string(times_[f]) + " s (expected finite, increasing times)");
  }
}

TractShape::TractShape(std::function<AreaFunction(double)> shape) : fn_(std::move(shape)) {
  frames_ = {fn_(0.0)};
  times_ = {0.0};
  frames_.front().validate("tract shape at t = 0");
  sections_ = frames_.front().area.size();
}

void TractShape::at(double t, AreaFunction& out) const {
  if (fn_) {
    out = fn_(t);
    const AreaFunction& a0 = frames_.front();
    out.validate(("tract shape at t = " + std::to_string(t) + " s").c_str());
    if (out.length != a0.length)
      throw InputError("tract shape at t = " + std::to_string(t) + " s: the section count or lengths changed (a function "
                       "shape must keep those of t = 0; give frames instead)");
    return;
  }
  if (frames_.size() == 1 || t <= times_.front()) {
    out = frames_.front();
    return;
  }
  if (t >= times_.back()) {
    out = frames_.back();
    return;
  }
  const std::size_t k = std::upper_bound(times_.begin(), times_.end(), t) - times_.begin();  // times_[k-1] <= t < times_[k]
  const double w = (t - times_[k - 1]) / (times_[k] - times_[k - 1]);
  const AreaFunction &a = frames_[k - 1], &b = frames_[k];
  out.area.resize(sections_);
  out.length.resize(sections_);
  for (std::size_t i = 0; i < sections_; ++i) {
    out.area[i] = a.area[i] + w * (b.area[i] - a.area[i]);
    out.length[i] = a.length[i] + w * (b.length[i] - a.length[i]);
  }
}

AreaFunction TractShape::at(double t) const {
  AreaFunction a;
  at(t, a);
  return a;
}

std::vector<double> TractShape::maxLengths() const {
  std::vector<double> l(sections_, 0.0);
  for (const AreaFunction& a : frames_)
    for (std::size_t i = 0; i < sections_; ++i) l[i] = std::max(l[i], a.length[i]);
  return l;
}

SpeechOptions SpeechOptions::standard() {
  SpeechOptions so;
  so.lossRate = 100;
  so.yieldingWalls = true;
  so.radiation = true;
  return so;
}

TubeOptions SpeechOptions::tubeOptions() const {
  TubeOptions t;
  t.soundSpeed = soundSpeed;
  t.density = density;
  t.lossRate = lossRate;
  t.yieldingWalls = yieldingWalls;
  t.wallMass = wallMass;
  t.wallResistance = wallResistance;
  t.wallStiffness = wallStiffness;
  t.radiation = radiation;
  return t;
}

// ---------------------------------------------------------------------------------------
// The grid

namespace {

struct Grid {
  int n = 0;                        // cells
  std::vector<int> cellsOf;         // per section
  std::vector<int> section;         // per cell
  // Coefficients for the current shape (updated per output sample when the shape moves).
  std::vector<double> dtOverL;      // boundary j = 1..n-1: dt / L_j (index j)
  std::vector<double> dtOverC;      // cell i: dt / C_i
  std::vector<double> wallArea;     // cell i: S_i dx_i (m^2)
  double area0 = 0, halfL0 = 0;     // first cell: area, half-cell inertance rho dx / 2A
  double lipArea = 0, halfLN = 0;   // last cell: area, half-cell inertance
  double dxMin = 0;

  Grid(const TractShape& tract, const SpeechOptions& o) {
    const std::vector<double> lmax = tract.maxLengths();
    for (double l : lmax) {
      const int k = std::max(1, static_cast<int>(std::ceil(l / o.maxCellLength - 1e-9)));
      cellsOf.push_back(k);
      for (int j = 0; j < k; ++j) section.push_back(static_cast<int>(cellsOf.size()) - 1);
    }
    n = static_cast<int>(section.size());
    dtOverL.assign(n + 1, 0.0);
    dtOverC.assign(n, 0.0);
    wallArea.assign(n, 0.0);
  }

  // Cell areas and lengths of a shape.
  void cells(const AreaFunction& a, std::vector<double>& A, std::vector<double>& dx) const {
    A.resize(n);
    dx.resize(n);
    for (int i = 0; i < n; ++i) {
      A[i] = a.area[section[i]];
      dx[i] = a.length[section[i]] / cellsOf[section[i]];
    }
  }

  // Largest eigenvalue bound (Gershgorin) of the undamped ladder for this shape: omega^2.
  double omegaSqBound(const AreaFunction& a, const SpeechOptions& o, bool glottisCoupled) const {
    std::vector<double> A, dx;
    cells(a, A, dx);
    const double rho = o.density, c2 = o.soundSpeed * o.soundSpeed;
    double worst = 0;
    for (int i = 0; i < n; ++i) {
      const double C = A[i] * dx[i] / (rho * c2);
      const double half = rho * dx[i] / (2 * A[i]);
      const double left = i == 0 ? (glottisCoupled ? 1 / half : 0.0) : 1 / (half + rho * dx[i - 1] / (2 * A[i - 1]));
      const double right = i == n - 1 ? 1 / half : 1 / (half + rho * dx[i + 1] / (2 * A[i + 1]));
      double wall = 0;
      if (o.yieldingWalls) wall = 2 * std::sqrt(M_PI * A[i]) * dx[i] / o.wallMass;
      worst = std::max(worst, 2 / C * (left + right + wall));
      if (o.yieldingWalls) worst = std::max(worst, o.wallStiffness / o.wallMass + wall / C);
    }
    return worst;
  }

  void update(const AreaFunction& a, const SpeechOptions& o, double dt) {
    const double rho = o.density, c2 = o.soundSpeed * o.soundSpeed;
    double prevHalf = 0;
    dxMin = 1e300;
    for (int i = 0; i < n; ++i) {
      const double A = a.area[section[i]], dx = a.length[section[i]] / cellsOf[section[i]];
      const double half = rho * dx / (2 * A);
      if (i > 0) dtOverL[i] = dt / (prevHalf + half);
      prevHalf = half;
      dtOverC[i] = dt * rho * c2 / (A * dx);
      wallArea[i] = o.yieldingWalls ? 2 * std::sqrt(M_PI * A) * dx : 0.0;
      dxMin = std::min(dxMin, dx);
      if (i == 0) {
        area0 = A;
        halfL0 = half;
      }
      if (i == n - 1) {
        lipArea = A;
        halfLN = half;
      }
    }
  }
};

// A glottal source: the prescribed flow or the two-mass model.
struct PrescribedSource {
  const std::function<double(double)>* flow;
  double step(double t, double, double, double, double, double) { return (*flow)(t); }
  double area() const { return 0.0; }
  static constexpr bool coupled = false;
};

struct TwoMassSource {
  TwoMassGlottis glottis;
  double step(double, double dt, double ps, double p0, double area0, double halfL0) {
    return glottis.step(dt, ps, p0, area0, halfL0);
  }
  double area() const { return glottis.minArea(); }
  static constexpr bool coupled = true;
};

template <class Source>
SpeechResult run(const TractShape& tract, Source& src, const std::function<double(double)>& ps, double duration,
                 const SpeechOptions& o) {
  if (!(duration > 0) || !std::isfinite(duration)) throw InputError("synthesis: duration must be positive");
  if (!(o.sampleRate > 0) || !(o.soundSpeed > 0) || !(o.density > 0) || !(o.lossRate >= 0) || !(o.maxCellLength > 0) ||
      !(o.courant > 0 && o.courant <= 1) || o.minOversample < 1 || !(o.listenerDistance > 0))
    throw InputError("synthesis: bad options (rates, speeds, density, loss rate, cell length, Courant number in (0, 1])");
  if (o.yieldingWalls && (!(o.wallMass > 0) || !(o.wallResistance >= 0) || !(o.wallStiffness >= 0)))
    throw InputError("synthesis: wall mass must be positive, resistance and stiffness >= 0");
  Grid grid(tract, o);
  const int n = grid.n;
  // Time step: Courant on the shortest cell and the ladder's leapfrog limit over all frames
  // (a function shape: at t = 0, with the area-independent bound 8 c^2 / dx^2 as a floor).
  double omega2 = 0, dxMin = 1e300;
  for (const AreaFunction& a : tract.frames()) {
    omega2 = std::max(omega2, grid.omegaSqBound(a, o, Source::coupled));
    grid.update(a, o, 1.0);
    dxMin = std::min(dxMin, grid.dxMin);
  }
  if (tract.isFunction()) omega2 = std::max(omega2, 8 * o.soundSpeed * o.soundSpeed / (dxMin * dxMin));
  const double dtMax = std::min(o.courant * dxMin / o.soundSpeed, 0.95 * 2 / std::sqrt(omega2));
  const int M = std::max(o.minOversample, static_cast<int>(std::ceil(1 / (dtMax * o.sampleRate) - 1e-9)));
  const double dt = 1 / (M * o.sampleRate), rho = o.density, c = o.soundSpeed;

  AreaFunction shape;
  tract.at(0.0, shape);
  grid.update(shape, o, dt);
  std::vector<double> p(n, 0.0), U(n + 1, 0.0), w(n, 0.0), y(n, 0.0);
  double UL = 0;  // flow through the radiation inertance
  const long outSamples = static_cast<long>(std::ceil(duration * o.sampleRate));
  const long steps = outSamples * M;
  std::vector<double> dUlips(steps), lip(steps), glot(steps), garea;
  if (Source::coupled) garea.resize(steps);
  const double damp = 0.5 * o.lossRate * dt;
  const double wm = o.wallMass / dt, wb = 0.5 * o.wallResistance;
  long s = 0;
  for (long k = 0; k < outSamples; ++k) {
    const double tk = k / o.sampleRate;
    if (!tract.isStatic() && k > 0) {
      tract.at(tk, shape);
      grid.update(shape, o, dt);
    }
    const double pSub = ps ? ps(tk) : 0.0;
    // Radiation load of the current lip opening.
    const double Alip = grid.lipArea;
    const double R = 128 * rho * c / (9 * M_PI * M_PI * Alip), Lr = 8 * rho / (3 * M_PI * std::sqrt(M_PI * Alip));
    const double m = grid.halfLN / dt;
    const double* dtL = grid.dtOverL.data();
    const double* dtC = grid.dtOverC.data();
    const double* Sw = grid.wallArea.data();
    for (int sub = 0; sub < M; ++sub, ++s) {
      const double t = (s + 0.5) * dt;  // the velocities live at half steps
      U[0] = src.step(t, dt, pSub, p[0], grid.area0, grid.halfL0);
      for (int j = 1; j < n; ++j) U[j] = (U[j] * (1 - damp) + dtL[j] * (p[j - 1] - p[j])) / (1 + damp);
      const double Uold = U[n];
      // Lips: m (U' - U) = dt [p_{n-1} - p_out - (r m dt)(U' + U)/2], p_out = R (U' - UL).
      if (o.radiation) {
        U[n] = ((m * (1 - damp)) * U[n] + p[n - 1] + R * UL) / (m * (1 + damp) + R);
        UL += dt * R * (U[n] - UL) / Lr;
      } else {
        U[n] = (m * (1 - damp) * U[n] + p[n - 1]) / (m * (1 + damp));
      }
      if (o.yieldingWalls) {
        for (int i = 0; i < n; ++i) {
          w[i] = ((wm - wb) * w[i] + p[i] - o.wallStiffness * y[i]) / (wm + wb);
          y[i] += dt * w[i];
        }
        for (int i = 0; i < n; ++i) p[i] += dtC[i] * (U[i] - U[i + 1] - Sw[i] * w[i]);
      } else {
        for (int i = 0; i < n; ++i) p[i] += dtC[i] * (U[i] - U[i + 1]);
      }
      dUlips[s] = (U[n] - Uold) / dt;
      lip[s] = U[n];
      glot[s] = U[0];
      if (Source::coupled) garea[s] = src.area();
    }
    if (!std::isfinite(U[n]) || !std::isfinite(p[0]) || !std::isfinite(U[0]))
      throw NumericalError("synthesis: the solution diverged at t = " + std::to_string(tk) + " s");
  }
  SpeechResult r;
  r.sampleRate = o.sampleRate;
  r.internalRate = M * o.sampleRate;
  r.oversample = M;
  r.cells = n;
  const std::vector<double> h = decimationFilter(M);
  r.pressure = decimate(dUlips, M, h);
  const double scale = rho / (4 * M_PI * o.listenerDistance);  // monopole at the lips
  for (double& v : r.pressure) v *= scale;
  r.lipFlow = decimate(lip, M, h);
  r.glottalFlow = decimate(glot, M, h);
  if (Source::coupled) r.glottalArea = decimate(garea, M, h);
  return r;
}

}  // namespace

SpeechResult synthesizeVoiced(const TractShape& tract, const GlottisParams& g, double duration, const SpeechOptions& o,
                              const std::function<double(double)>& subglottalPressure) {
  TwoMassSource src{TwoMassGlottis(g)};
  std::function<double(double)> ps = subglottalPressure;
  if (!ps) {
    const double P = g.subglottalPressure, T = g.onset;
    ps = [P, T](double t) { return t >= T ? P : P * 0.5 * (1 - std::cos(M_PI * t / T)); };
  }
  return run(tract, src, ps, duration, o);
}

SpeechResult synthesizeFromFlow(const TractShape& tract, const std::function<double(double)>& glottalFlow, double duration,
                                const SpeechOptions& o) {
  if (!glottalFlow) throw InputError("synthesis: no glottal flow function");
  PrescribedSource src{&glottalFlow};
  return run(tract, src, {}, duration, o);
}

}  // namespace orosim::acoustics
