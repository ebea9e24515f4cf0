#include "acoustics/tube.h"

#include <cmath>
#include <limits>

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

struct Abcd {
  cd a, b, c, d;
  Abcd operator*(const Abcd& o) const {
    return {a * o.a + b * o.c, a * o.b + b * o.d, c * o.a + d * o.c, c * o.b + d * o.d};
  }
};

// One cylindrical section as a transmission line with per-unit-length series impedance Z
// (inertance + viscous resistance) and shunt admittance Y (compliance + thermal
// conductance + yielding wall), after Flanagan (1972).
Abcd section(double A, double l, double w, const TubeOptions& o) {
  const double rho = o.density, c = o.soundSpeed;
  const double S = 2 * std::sqrt(M_PI * A);  // perimeter of a circular section
  cd Z(0, w * rho / A);
  cd Y(0, w * A / (rho * c * c));
  if (o.viscousLosses) Z += S / (A * A) * std::sqrt(w * rho * o.viscosity / 2);
  if (o.lossRate > 0) Z += rho * o.lossRate / A;
  if (o.thermalLosses) Y += S * (o.heatRatio - 1) / (rho * c * c) * std::sqrt(w * o.thermalDiffusivity / 2);
  if (o.yieldingWalls) {
    const cd zw = cd(o.wallResistance, w * o.wallMass - o.wallStiffness / w);  // per unit area
    Y += S / zw;
  }
  // gamma = sqrt(Z Y), z0 = Z / gamma; cosh and sinh from one exponential.
  const cd g = std::sqrt(Z * Y), z0 = Z / g;
  const cd e = std::exp(g * l), ei = 1.0 / e;
  const cd ch = 0.5 * (e + ei), sh = 0.5 * (e - ei);
  return {ch, z0 * sh, sh / z0, ch};
}

cd transferUnchecked(const AreaFunction& a, double f, const TubeOptions& o);

}  // namespace

cd transferFunction(const AreaFunction& a, double f, const TubeOptions& o) {
  a.validate("area function");
  if (!(f > 0)) throw InputError("transfer function: frequency must be positive");
  return transferUnchecked(a, f, o);
}

namespace {
cd transferUnchecked(const AreaFunction& a, double f, const TubeOptions& o) {
  const double w = 2 * M_PI * f;
  Abcd K{1, 0, 0, 1};
  for (std::size_t i = 0; i < a.area.size(); ++i) K = K * section(a.area[i], a.length[i], w, o);
  // [P_g, U_g] = K [P_l, U_l]; at the lips P_l = Z_rad U_l.
  cd zr = 0;
  if (o.radiation) {
    const double A = a.area.back(), rho = o.density, c = o.soundSpeed;
    const double R = 128 * rho * c / (9 * M_PI * M_PI * A), L = 8 * rho / (3 * M_PI * std::sqrt(M_PI * A));
    const cd jwL(0, w * L);
    zr = R * jwL / (R + jwL);
  }
  return 1.0 / (K.c * zr + K.d);
}
}  // namespace

std::vector<Formant> formants(const AreaFunction& a, const TubeOptions& o, double fmin, double fmax, double df, double minDrop) {
  a.validate("area function");
  if (!(fmin > 0) || !(fmax > fmin) || !(df > 0)) throw InputError("formants: expected 0 < fmin < fmax and df > 0");
  auto dB = [&](double x) { return 20 * std::log10(std::abs(transferUnchecked(a, x, o)) + 1e-300); };
  // The tube's transfer function is all-pole (no zeros between formants), so its peaks are
  // found on a coarse grid (10 df) and each is then resolved on the fine grid df around it:
  // the same peaks as a scan of the whole range at df, for a tenth of the evaluations.
  const double coarse = 10 * df;
  std::vector<double> f, db;
  for (double x = fmin; x <= fmax; x += coarse) {
    f.push_back(x);
    db.push_back(dB(x));
  }
  std::vector<Formant> out;
  const int n = static_cast<int>(f.size());
  for (int i = 1; i + 1 < n; ++i) {
    if (!(db[i] > db[i - 1] && db[i] >= db[i + 1])) continue;
    // Drop on both sides to the neighbouring minima.
    int l = i, r = i;
    while (l > 0 && db[l - 1] <= db[l]) --l;
    while (r + 1 < n && db[r + 1] <= db[r]) ++r;
    // Fine grid over the bracketing coarse interval.
    std::vector<double> ff, fd;
    for (double x = f[i - 1]; x <= f[i + 1] + 1e-9 * df; x += df) {
      ff.push_back(x);
      fd.push_back(dB(x));
    }
    int m = 1;
    for (int k = 1; k + 1 < static_cast<int>(ff.size()); ++k)
      if (fd[k] > fd[m]) m = k;
    const double y0 = fd[m - 1], y1 = fd[m], y2 = fd[m + 1];
    const double denom = y0 - 2 * y1 + y2;
    const double off = denom != 0 ? 0.5 * (y0 - y2) / denom : 0.0;
    const double peakF = ff[m] + off * df, peakDb = y1 - 0.25 * (y0 - y2) * off;
    if (peakDb - db[l] < minDrop || peakDb - db[r] < minDrop) continue;
    // -3 dB points: the coarse interval where |H| crosses peak - 3 dB, then bisection.
    auto crossing = [&](int dir) {
      double inside = peakF, outside = std::numeric_limits<double>::quiet_NaN();
      for (double x = peakF + dir * df; x >= fmin && x <= fmax; x += dir * coarse) {
        if (dB(x) <= peakDb - 3) {
          outside = x;
          break;
        }
        inside = x;
      }
      if (std::isnan(outside)) return outside;
      for (int it = 0; it < 30 && std::abs(outside - inside) > 1e-2 * df; ++it) {
        const double mid = 0.5 * (inside + outside);
        (dB(mid) <= peakDb - 3 ? outside : inside) = mid;
      }
      return 0.5 * (inside + outside);
    };
    const double lo = crossing(-1), hi = crossing(+1);
    out.push_back({peakF, hi - lo});
  }
  return out;
}

}  // namespace orosim::acoustics
