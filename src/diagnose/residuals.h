// Residual analysis for `orosim diagnose` (issue 11, step 1): the disagreement between the
// model's tracked tissue points and their measured positions, r(p, t) = model - measured
// (m, 3 per point and frame), summarised the ways the candidate effects' detectors need:
//   - RMS overall, per point (spatial map) and per frame (time course);
//   - the time-constant part (each point's mean over the frames) against the rest;
//   - symmetric / antisymmetric parts about the midsagittal plane y = y0: each point is
//     paired with the point nearest its mirror image (rest positions); a pair (p, q) splits
//     into (r_p + S r_q) / 2 and (r_p - S r_q) / 2 with S = diag(1, -1, 1); a point on the
//     plane pairs with itself, so its antisymmetric part is its sideways residual;
//   - whiteness over time: the lag-k autocorrelations of the per-point, per-component
//     residual series (means removed), pooled, and the Ljung-Box statistic against the
//     chi-square 95 % quantile;
//   - correlation of the residual magnitude with a scalar state per point and frame
//     (distance to the palate, displacement magnitude, an activation), and the mean
//     component along a direction field (e.g. the palate normal).
// Plain Eigen; no model or file I/O here.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

namespace orosim::diagnose {

using Vec3 = Eigen::Vector3d;

// residual[t][p]: frame t, point p. Every frame has the same number of points.
struct PointResiduals {
  std::vector<std::string> names;            // one per point (may be empty)
  std::vector<Vec3> rest;                    // point positions at TF1 (m): pairing, maps
  std::vector<std::vector<Vec3>> residual;   // model - measured (m)
  std::vector<double> times;                 // s, one per frame
};

struct SymmetrySplit {
  bool testable = false;       // enough points have a mirror partner on the other side
  int pairs = 0;               // off-plane pairs (each counted once)
  int onPlane = 0;             // points within the tolerance of the plane
  int unpaired = 0;            // points without a partner
  double symmetricEnergy = 0;  // sum over paired points and frames of |r_sym|^2 (m^2)
  double antisymmetricEnergy = 0;
  double antisymmetricFraction = 0;  // anti / (sym + anti); 0 when untestable
};

struct Whiteness {
  std::vector<double> autocorrelation;  // lags 1..L, pooled over points and components
  double ljungBox = 0;                  // Q = N (N + 2) sum_k rho_k^2 / (N - m k), m = 3 x points
                                        // series of n frames pooled, N = m n
  int degreesOfFreedom = 0;             // L
  double quantile95 = 0;                // chi-square_L 95 % quantile (Wilson-Hilferty)
  bool white = false;                   // Q below the quantile
};

struct ResidualSummary {
  double rms = 0;                      // over all points and frames (m)
  std::vector<double> rmsPerPoint;     // spatial map
  std::vector<double> rmsPerFrame;     // time course
  double constantFraction = 0;         // energy of the per-point means / total energy
  std::vector<Vec3> meanPerPoint;      // the time-constant residual of each point
  SymmetrySplit symmetry;
  Whiteness whiteness;
};

struct SummaryOptions {
  double midsagittalY = 0;       // y of the midsagittal plane (m)
  double planeTolerance = 1e-3;  // a point this close to the plane pairs with itself (m)
  double pairTolerance = 2e-3;   // a mirror partner must lie this close to the mirror image (m)
  int minPairs = 4;              // fewer mirror pairs: the symmetry split is untestable
  int lags = 5;                  // whiteness lags (capped at frames - 2)
};

// Throws InputError on ragged input (frames of different sizes, rest of another size, no
// frames, non-finite values).
ResidualSummary summarise(const PointResiduals& r, const SummaryOptions& o = {});

// The residuals of one channel of an inverse run, read from its `tracked_positions.csv`
// (mm; per step each target's model position NAME_x.. and its target NAME_target_x..):
// `markers` false takes the tissue points, true the body markers ("marker:" names). The
// rest positions are the targets of the first row (the first step's end, 10 ms after TF1
// at the default step: close enough for mirror pairing). Throws InputError naming the file
// when the unit is not mm, a target column is missing or the channel is empty.
PointResiduals readTrackedPositions(const std::string& path, bool markers = false);

// Pearson correlation of |r(p, t)| with state[t][p] over all points and frames (0 when
// either has no variance).
double correlationWithState(const PointResiduals& r, const std::vector<std::vector<double>>& state);

// Mean over points and frames of r(p, t) . n(p, t) for a unit direction field, and the
// fraction of the residual energy along it.
struct AlongField {
  double mean = 0;            // m
  double energyFraction = 0;  // sum (r.n)^2 / sum |r|^2
};
AlongField alongField(const PointResiduals& r, const std::vector<std::vector<Vec3>>& direction);

// The chi-square 95 % quantile with k degrees of freedom (Wilson-Hilferty: within 0.6 % of
// the exact value for k >= 3, 0.3 % for k >= 5).
double chiSquare95(int k);

}  // namespace orosim::diagnose
