#include "src/diagnose/residuals.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/core/csv.h"
#include "src/core/error.h"
#include "src/core/text_input.h"

namespace orosim::diagnose {

namespace {

void check(const PointResiduals& r) {
  if (r.residual.empty()) throw InputError("residual analysis: no frames");
  const std::size_t n = r.rest.size();
  if (n == 0) throw InputError("residual analysis: no points");
  if (!r.times.empty() && r.times.size() != r.residual.size())
    throw InputError("residual analysis: " + std::to_string(r.times.size()) + " frame times for " +
                     std::to_string(r.residual.size()) + " frames");
  for (std::size_t t = 0; t < r.residual.size(); ++t) {
    if (r.residual[t].size() != n)
      throw InputError("residual analysis: frame " + std::to_string(t) + " has " + std::to_string(r.residual[t].size()) +
                       " points, expected " + std::to_string(n) + " (one per rest position)");
    for (std::size_t p = 0; p < n; ++p)
      if (!r.residual[t][p].allFinite())
        throw InputError("residual analysis: frame " + std::to_string(t) + ", point " + std::to_string(p) + ": not finite");
  }
  for (std::size_t p = 0; p < n; ++p)
    if (!r.rest[p].allFinite()) throw InputError("residual analysis: rest position of point " + std::to_string(p) + ": not finite");
}

const Eigen::Vector3d kMirror(1, -1, 1);

SymmetrySplit symmetry(const PointResiduals& r, const SummaryOptions& o) {
  SymmetrySplit s;
  const int n = static_cast<int>(r.rest.size());
  // Partner of each point: the nearest point to its mirror image, kept only when the
  // relation is mutual and close.
  std::vector<int> partner(n, -1);
  for (int p = 0; p < n; ++p) {
    if (std::abs(r.rest[p][1] - o.midsagittalY) <= o.planeTolerance) {
      partner[p] = p;
      continue;
    }
    Vec3 image = r.rest[p];
    image[1] = 2 * o.midsagittalY - image[1];
    double best = std::numeric_limits<double>::infinity();
    int q = -1;
    for (int k = 0; k < n; ++k) {
      if (k == p) continue;
      const double d = (r.rest[k] - image).norm();
      if (d < best) best = d, q = k;
    }
    if (q >= 0 && best <= o.pairTolerance) partner[p] = q;
  }
  for (int p = 0; p < n; ++p)
    if (partner[p] >= 0 && partner[p] != p && partner[partner[p]] != p) partner[p] = -1;
  for (int p = 0; p < n; ++p) {
    const int q = partner[p];
    if (q < 0) {
      ++s.unpaired;
      continue;
    }
    if (q == p) {
      ++s.onPlane;
    } else if (p < q) {
      ++s.pairs;
    } else {
      continue;  // the pair was counted from its lower index
    }
    for (const auto& frame : r.residual) {
      const Vec3 mirrored = frame[q].cwiseProduct(kMirror);
      const Vec3 sym = 0.5 * (frame[p] + mirrored), anti = 0.5 * (frame[p] - mirrored);
      // Both members of a pair carry the same parts (mirrored): count them twice; a point
      // on the plane once.
      const double w = q == p ? 1.0 : 2.0;
      s.symmetricEnergy += w * sym.squaredNorm();
      s.antisymmetricEnergy += w * anti.squaredNorm();
    }
  }
  s.testable = s.pairs >= o.minPairs;
  const double total = s.symmetricEnergy + s.antisymmetricEnergy;
  s.antisymmetricFraction = s.testable && total > 0 ? s.antisymmetricEnergy / total : 0.0;
  return s;
}

Whiteness whiteness(const PointResiduals& r, const std::vector<Vec3>& mean, int lags) {
  Whiteness w;
  const int nt = static_cast<int>(r.residual.size()), np = static_cast<int>(r.rest.size());
  const int L = std::max(0, std::min(lags, nt - 2));
  w.degreesOfFreedom = L;
  if (L == 0) return w;
  // Pooled autocorrelation: sum over series of the lag-k products over the sum of squares.
  std::vector<double> num(L + 1, 0.0);
  for (int p = 0; p < np; ++p)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k <= L; ++k)
        for (int t = k; t < nt; ++t)
          num[k] += (r.residual[t][p][c] - mean[p][c]) * (r.residual[t - k][p][c] - mean[p][c]);
  w.autocorrelation.assign(L, 0.0);
  if (!(num[0] > 0)) return w;  // no fluctuation at all: nothing to test
  // The pooled estimate averages 3 np series of nt frames: its null variance is that of one
  // series of N = 3 np nt samples, so Q takes N (series that are correlated with each other,
  // as neighbouring points are, make Q larger: the test then errs towards "not white").
  const double N = 3.0 * np * nt;
  // Removing each series' own mean biases its autocorrelation by -(n - k) / (n (n - 1)) under
  // the null; pooled over many series that bias would dominate Q, so Q takes it out.
  for (int k = 1; k <= L; ++k) {
    w.autocorrelation[k - 1] = num[k] / num[0];
    const double rho = w.autocorrelation[k - 1] + (nt - k) / (static_cast<double>(nt) * (nt - 1));
    w.ljungBox += rho * rho / (N - 3.0 * np * k);
  }
  w.ljungBox *= N * (N + 2);
  w.quantile95 = chiSquare95(L);
  w.white = w.ljungBox < w.quantile95;
  return w;
}

}  // namespace

double chiSquare95(int k) {
  if (k < 1) throw InputError("chi-square quantile: expected at least 1 degree of freedom, got " + std::to_string(k));
  constexpr double z = 1.6448536269514722;  // standard normal 95 % quantile
  const double a = 2.0 / (9.0 * k);
  const double b = 1 - a + z * std::sqrt(a);
  return k * b * b * b;
}

ResidualSummary summarise(const PointResiduals& r, const SummaryOptions& o) {
  check(r);
  ResidualSummary s;
  const int nt = static_cast<int>(r.residual.size()), np = static_cast<int>(r.rest.size());
  s.rmsPerPoint.assign(np, 0.0);
  s.rmsPerFrame.assign(nt, 0.0);
  s.meanPerPoint.assign(np, Vec3::Zero());
  double total = 0;
  for (int t = 0; t < nt; ++t)
    for (int p = 0; p < np; ++p) {
      const double e = r.residual[t][p].squaredNorm();
      total += e;
      s.rmsPerPoint[p] += e / nt;
      s.rmsPerFrame[t] += e / np;
      s.meanPerPoint[p] += r.residual[t][p] / nt;
    }
  for (double& v : s.rmsPerPoint) v = std::sqrt(v);
  for (double& v : s.rmsPerFrame) v = std::sqrt(v);
  s.rms = std::sqrt(total / (static_cast<double>(nt) * np));
  double constant = 0;
  for (const Vec3& m : s.meanPerPoint) constant += nt * m.squaredNorm();
  s.constantFraction = total > 0 ? constant / total : 0.0;
  s.symmetry = symmetry(r, o);
  s.whiteness = whiteness(r, s.meanPerPoint, o.lags);
  return s;
}

PointResiduals readTrackedPositions(const std::string& path, bool markers) {
  const core::CsvTable t = core::readCsv(path);
  if (core::lowerAscii(t.metadata("unit")) != "mm")
    throw InputError(path + ": expected a '# unit: mm' comment (orosim inverse's tracked_positions.csv)");
  const int time = t.column("time_s", path);
  struct Columns {
    std::string name;
    int model[3], target[3];
  };
  std::vector<Columns> points;
  const std::string suffix = "_x";
  for (const std::string& c : t.columns) {
    if (c.size() <= suffix.size() || c.compare(c.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    const std::string name = c.substr(0, c.size() - suffix.size());
    if (name.size() > 7 && name.compare(name.size() - 7, 7, "_target") == 0) continue;
    if ((name.rfind("marker:", 0) == 0) != markers) continue;
    Columns col;
    col.name = name;
    for (int k = 0; k < 3; ++k) {
      const std::string axis(1, "xyz"[k]);
      col.model[k] = t.column(name + "_" + axis, path);
      col.target[k] = t.column(name + "_target_" + axis, path);
    }
    points.push_back(col);
  }
  if (points.empty())
    throw InputError(path + ": no " + std::string(markers ? "marker" : "tissue-point") + " columns (NAME_x, NAME_target_x, ...)");
  if (t.numRows() == 0) throw InputError(path + ": no rows");
  PointResiduals r;
  constexpr double mm = 1e-3;
  for (const Columns& c : points) {
    r.names.push_back(c.name);
    const auto& row = t.rows.front();
    r.rest.push_back(mm * Vec3(row[c.target[0]], row[c.target[1]], row[c.target[2]]));
  }
  for (const auto& row : t.rows) {
    r.times.push_back(row[time]);
    std::vector<Vec3> frame;
    for (const Columns& c : points)
      frame.push_back(mm * Vec3(row[c.model[0]] - row[c.target[0]], row[c.model[1]] - row[c.target[1]],
                                row[c.model[2]] - row[c.target[2]]));
    r.residual.push_back(std::move(frame));
  }
  return r;
}

double correlationWithState(const PointResiduals& r, const std::vector<std::vector<double>>& state) {
  check(r);
  if (state.size() != r.residual.size()) throw InputError("residual analysis: the state has a different number of frames");
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (std::size_t t = 0; t < state.size(); ++t) {
    if (state[t].size() != r.rest.size()) throw InputError("residual analysis: state frame " + std::to_string(t) + " has another number of points");
    for (std::size_t p = 0; p < r.rest.size(); ++p) {
      const double x = r.residual[t][p].norm(), y = state[t][p];
      if (!std::isfinite(y)) throw InputError("residual analysis: state at frame " + std::to_string(t) + ", point " + std::to_string(p) + ": not finite");
      n += 1, sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
    }
  }
  const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
  if (!(vx > 0) || !(vy > 0)) return 0.0;
  return (sxy - sx * sy / n) / std::sqrt(vx * vy);
}

AlongField alongField(const PointResiduals& r, const std::vector<std::vector<Vec3>>& direction) {
  check(r);
  if (direction.size() != r.residual.size()) throw InputError("residual analysis: the direction field has a different number of frames");
  AlongField a;
  double along = 0, total = 0, n = 0;
  for (std::size_t t = 0; t < direction.size(); ++t) {
    if (direction[t].size() != r.rest.size()) throw InputError("residual analysis: direction frame " + std::to_string(t) + " has another number of points");
    for (std::size_t p = 0; p < r.rest.size(); ++p) {
      const double len = direction[t][p].norm();
      if (!(std::abs(len - 1) < 1e-6))
        throw InputError("residual analysis: direction at frame " + std::to_string(t) + ", point " + std::to_string(p) + ": expected a unit vector");
      const double c = r.residual[t][p].dot(direction[t][p]);
      a.mean += c;
      along += c * c;
      total += r.residual[t][p].squaredNorm();
      n += 1;
    }
  }
  a.mean /= n;
  a.energyFraction = total > 0 ? along / total : 0.0;
  return a;
}

}  // namespace orosim::diagnose
