#include "acoustics/tube.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "src/core/error.h"

namespace orosim::acoustics {

using cd = std::complex<double>;

double AreaFunction::totalLength() const {
  double L = 0;
  for (double l : length) L += l;
  return L;
}

void AreaFunction::validate(const char* what) const {
  if (area.empty() || area.size() != length.size())
    throw InputError(std::string(what) + ": " + std::to_string(area.size()) + " areas and " + std::to_string(length.size()) +
                     " lengths (expected the same, non-zero number)");
  for (std::size_t i = 0; i < area.size(); ++i)
    if (!(area[i] > 0) || !(length[i] > 0) || !std::isfinite(area[i]) || !std::isfinite(length[i]))
      throw InputError(std::string(what) + ": section " + std::to_string(i) + " has area " + std::to_string(area[i]) +
                       " m^2 and length " + std::to_string(length[i]) + " m (expected positive finite values)");
}

namespace {

// The chain product, evaluated for a chunk of frequencies at once. Per section, the
// transmission line of per-unit-length series impedance Z (inertance, viscous resistance,
// the uniform loss) and shunt admittance Y (compliance, thermal conductance, yielding wall;
// Flanagan 1972) has the chain matrix
//     [[cosh(g l), Z l shg], [Y l shg, cosh(g l)]],   g = sqrt(Z Y), shg = sinh(g l) / (g l),
// both even functions of g, so of u = Z Y l^2: their Taylor series in u (Horner) replace the
// complex square root and exponential while |u| is moderate (the usual case: k l < 2), the
// exponential form is used beyond. Only the bottom row of the product is needed for
// U_l / U_g = 1 / (K_c Z_rad + K_d), carried as a row vector (4 complex products a section
// instead of 8). Real and imaginary parts are kept apart so the loops over the chunk vectorise.
// Everything that depends on the frequency alone (viscous and thermal factors, wall
// admittance, radiation) is computed once per frequency, not per section.
constexpr int kChunk = 32;

struct Tube {
  const AreaFunction& a;
  const TubeOptions& o;
  std::vector<double> S;  // perimeters
  Tube(const AreaFunction& af, const TubeOptions& opt) : a(af), o(opt) {
    for (double A : a.area) S.push_back(2 * std::sqrt(M_PI * A));
  }
  // |D|^2 and D = K_c Z_rad + K_d (H = 1 / D) for n <= kChunk frequencies.
  void eval(const double* f, int n, double* dr, double* di) const;
};

void Tube::eval(const double* f, int n, double* outR, double* outI) const {
  const double rho = o.density, c = o.soundSpeed, rc2 = rho * c * c;
  double w[kChunk], visc[kChunk], therm[kChunk], ywr[kChunk], ywi[kChunk];
  double rcr[kChunk], rci[kChunk], rdr[kChunk], rdi[kChunk];
  double ur[kChunk], ui[kChunk], zr[kChunk], zi[kChunk], yr[kChunk], yi[kChunk];
  for (int k = 0; k < n; ++k) {
    w[k] = 2 * M_PI * f[k];
    visc[k] = o.viscousLosses ? std::sqrt(w[k] * rho * o.viscosity / 2) : 0.0;
    therm[k] = o.thermalLosses ? (o.heatRatio - 1) / rc2 * std::sqrt(w[k] * o.thermalDiffusivity / 2) : 0.0;
    ywr[k] = ywi[k] = 0;
    if (o.yieldingWalls) {
      const cd y = 1.0 / cd(o.wallResistance, w[k] * o.wallMass - o.wallStiffness / w[k]);  // per unit area
      ywr[k] = y.real();
      ywi[k] = y.imag();
    }
    rcr[k] = rci[k] = rdi[k] = 0;
    rdr[k] = 1;
  }
  for (std::size_t i = 0; i < a.area.size(); ++i) {
    const double A = a.area[i], l = a.length[i], Si = S[i], l2 = l * l;
    const double zLoss = rho * o.lossRate / A, zVisc = Si / (A * A), zInert = rho / A, yComp = A / rc2;
    double umax = 0;
    for (int k = 0; k < n; ++k) {
      zr[k] = zVisc * visc[k] + zLoss;
      zi[k] = w[k] * zInert;
      yr[k] = Si * (therm[k] + ywr[k]);
      yi[k] = w[k] * yComp + Si * ywi[k];
      ur[k] = (zr[k] * yr[k] - zi[k] * yi[k]) * l2;
      ui[k] = (zr[k] * yi[k] + zi[k] * yr[k]) * l2;
      umax = std::max(umax, ur[k] * ur[k] + ui[k] * ui[k]);
    }
    // Terms of the series: the remainder after the u^N term is below |u|^(N+1) / (2N+2)!.
    int N = 0;
    if (umax <= 1.0) N = 8;        // 1 / 18!  < 2e-16
    else if (umax <= 16.0) N = 13;  // 4^14 / 28! < 1e-21 (|u| <= 4)
    double chr[kChunk], chi[kChunk], shr[kChunk], shi[kChunk];
    if (N > 0) {
      for (int k = 0; k < n; ++k) {
        // Horner: ch = sum u^m / (2m)!, sh = sum u^m / (2m+1)!.
        double pr = 1, pi = 0, qr = 1, qi = 0;
        for (int m = N; m >= 1; --m) {
          const double ca = 1.0 / ((2.0 * m - 1) * (2.0 * m)), cb = 1.0 / ((2.0 * m) * (2.0 * m + 1));
          const double tr = ur[k] * pr - ui[k] * pi, ti = ur[k] * pi + ui[k] * pr;
          pr = 1 + ca * tr;
          pi = ca * ti;
          const double sr = ur[k] * qr - ui[k] * qi, si = ur[k] * qi + ui[k] * qr;
          qr = 1 + cb * sr;
          qi = cb * si;
        }
        chr[k] = pr;
        chi[k] = pi;
        shr[k] = qr;
        shi[k] = qi;
      }
    } else {
      for (int k = 0; k < n; ++k) {
        const cd g = std::sqrt(cd(ur[k], ui[k]));  // g l
        const cd e = std::exp(g), ei = 1.0 / e;
        const cd ch = 0.5 * (e + ei), sh = 0.5 * (e - ei) / g;
        chr[k] = ch.real();
        chi[k] = ch.imag();
        shr[k] = sh.real();
        shi[k] = sh.imag();
      }
    }
    for (int k = 0; k < n; ++k) {
      // b = Z l shg, c = Y l shg; (rc, rd) <- (rc ch + rd c, rc b + rd ch).
      const double br = l * (zr[k] * shr[k] - zi[k] * shi[k]), bi = l * (zr[k] * shi[k] + zi[k] * shr[k]);
      const double cr = l * (yr[k] * shr[k] - yi[k] * shi[k]), ci = l * (yr[k] * shi[k] + yi[k] * shr[k]);
      const double ncr = rcr[k] * chr[k] - rci[k] * chi[k] + rdr[k] * cr - rdi[k] * ci;
      const double nci = rcr[k] * chi[k] + rci[k] * chr[k] + rdr[k] * ci + rdi[k] * cr;
      const double ndr = rcr[k] * br - rci[k] * bi + rdr[k] * chr[k] - rdi[k] * chi[k];
      const double ndi = rcr[k] * bi + rci[k] * br + rdr[k] * chi[k] + rdi[k] * chr[k];
      rcr[k] = ncr;
      rci[k] = nci;
      rdr[k] = ndr;
      rdi[k] = ndi;
    }
  }
  // [P_g, U_g] = K [P_l, U_l]; at the lips P_l = Z_rad U_l (0 for an ideal open end).
  const double Al = a.area.back();
  const double R = 128 * rho * c / (9 * M_PI * M_PI * Al), L = 8 * rho / (3 * M_PI * std::sqrt(M_PI * Al));
  for (int k = 0; k < n; ++k) {
    cd zrad = 0;
    if (o.radiation) {
      const cd jwL(0, w[k] * L);
      zrad = R * jwL / (R + jwL);
    }
    const cd d = cd(rcr[k], rci[k]) * zrad + cd(rdr[k], rdi[k]);
    outR[k] = d.real();
    outI[k] = d.imag();
  }
}

cd denominator(const Tube& t, double f) {
  double r, i;
  t.eval(&f, 1, &r, &i);
  return {r, i};
}

double norm2(const Tube& t, double f) { return std::norm(denominator(t, f)); }

// The minimum of g on [lo, hi] (Brent: golden section with parabolic steps), from x0.
double brentMinimum(const Tube& t, double lo, double hi, double x0, double tol, double& gmin) {
  const double golden = 0.3819660112501051;
  double x = x0, v = x0, w = x0, fx = norm2(t, x), fv = fx, fw = fx, d = 0, e = 0;
  for (int it = 0; it < 100; ++it) {
    const double m = 0.5 * (lo + hi), tol1 = tol + 1e-12 * std::abs(x), tol2 = 2 * tol1;
    if (std::abs(x - m) <= tol2 - 0.5 * (hi - lo)) break;
    bool golden_step = true;
    if (std::abs(e) > tol1) {
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2 * (q - r);
      if (q > 0) p = -p;
      q = std::abs(q);
      const double eOld = e;
      e = d;
      if (std::abs(p) < std::abs(0.5 * q * eOld) && p > q * (lo - x) && p < q * (hi - x)) {
        d = p / q;
        const double u = x + d;
        if (u - lo < tol2 || hi - u < tol2) d = x < m ? tol1 : -tol1;
        golden_step = false;
      }
    }
    if (golden_step) {
      e = (x < m ? hi : lo) - x;
      d = golden * e;
    }
    const double u = std::abs(d) >= tol1 ? x + d : x + (d > 0 ? tol1 : -tol1);
    const double fu = norm2(t, u);
    if (fu <= fx) {
      (u < x ? hi : lo) = x;
      v = w; fv = fw;
      w = x; fw = fx;
      x = u; fx = fu;
    } else {
      (u < x ? lo : hi) = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw;
        w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  gmin = fx;
  return x;
}

// Root of g(f) = target between a (g < target) and b (g >= target): Illinois regula falsi.
double crossing(const Tube& t, double a, double b, double target, double tol) {
  double fa = norm2(t, a) - target, fb = norm2(t, b) - target;
  int side = 0;
  for (int it = 0; it < 60 && std::abs(b - a) > tol; ++it) {
    const double x = (a * fb - b * fa) / (fb - fa);
    const double fx = norm2(t, x) - target;
    if ((fx < 0) == (fa < 0)) {
      a = x;
      fa = fx;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = x;
      fb = fx;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
  }
  return 0.5 * (a + b);
}

}  // namespace

cd transferFunction(const AreaFunction& a, double f, const TubeOptions& o) {
  a.validate("area function");
  if (!(f > 0)) throw InputError("transfer function: frequency must be positive");
  return 1.0 / denominator(Tube(a, o), f);
}

std::vector<Formant> formants(const AreaFunction& a, const TubeOptions& o, double fmin, double fmax, double df, double minDrop) {
  a.validate("area function");
  if (!(fmin > 0) || !(fmax > fmin) || !(df > 0)) throw InputError("formants: expected 0 < fmin < fmax and df > 0");
  const Tube tube(a, o);
  // The tube's transfer function is all-pole (no zeros between formants), so its peaks are
  // bracketed on a coarse grid (10 df) evaluated in chunks; each is then located by Brent's
  // minimisation of |D|^2 = 1/|H|^2 (smooth even at a lossless pole, where |H| is not) to
  // df / 1000, and its -3 dB points (|D|^2 = 2 |D|^2_min) by regula falsi from the grid's
  // bracket.
  const double coarse = 10 * df, tol = 1e-3 * df;
  std::vector<double> f, g;
  for (double x = fmin; x <= fmax + 1e-9 * coarse; x += coarse) f.push_back(x);
  const int n = static_cast<int>(f.size());
  g.resize(n);
  for (int k0 = 0; k0 < n; k0 += kChunk) {
    const int m = std::min(kChunk, n - k0);
    double dr[kChunk], di[kChunk];
    tube.eval(&f[k0], m, dr, di);
    for (int k = 0; k < m; ++k) g[k0 + k] = dr[k] * dr[k] + di[k] * di[k];
  }
  auto dB = [](double gg) { return -10 * std::log10(gg + 1e-300); };
  std::vector<Formant> out;
  for (int i = 1; i + 1 < n; ++i) {
    if (!(g[i] < g[i - 1] && g[i] <= g[i + 1])) continue;
    // Drop on both sides to the neighbouring minima of |H|.
    int l = i, r = i;
    while (l > 0 && g[l - 1] >= g[l]) --l;
    while (r + 1 < n && g[r + 1] >= g[r]) ++r;
    double gmin;
    const double peakF = brentMinimum(tube, f[i - 1], f[i + 1], f[i], tol, gmin);
    const double peakDb = dB(gmin);
    if (peakDb - dB(g[l]) < minDrop || peakDb - dB(g[r]) < minDrop) continue;
    const double target = 2 * gmin;
    auto edge = [&](int dir) {
      int k = peakF >= f[i] ? (dir > 0 ? i + 1 : i) : (dir > 0 ? i : i - 1);  // first grid point beyond the peak
      double inner = peakF;
      while (k >= 0 && k < n && g[k] < target) {
        inner = f[k];
        k += dir;
      }
      if (k < 0 || k >= n) return std::numeric_limits<double>::quiet_NaN();
      return crossing(tube, inner, f[k], target, tol);
    };
    const double lo = edge(-1), hi = edge(+1);
    out.push_back({peakF, hi - lo});
  }
  return out;
}

}  // namespace orosim::acoustics
