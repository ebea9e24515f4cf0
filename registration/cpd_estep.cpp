#include "registration/cpd_estep.h"

#include "registration/fast_exp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace orosim::registration {

namespace {

constexpr double kPi = 3.14159265358979323846;
// The grid search replaces the dense sweep when it visits fewer than this share of the pairs
// (a visited pair costs about half a dense one; 0.3 and 0.6 were within noise on the 5k x 5k
// bench).
constexpr double kGridShare = 0.5;

// Adds data point n with kernel values k[j] of the centroids idx[j] to the accumulators.
void accumulate(EStep& e, const PointSet& X, Eigen::Index n, double c, const double* k, const int* idx,
                Eigen::Index count, bool wantBest) {
  double s = 0;
  for (Eigen::Index j = 0; j < count; ++j) s += k[j];
  const double den = s + c;
  if (!(den > 0)) return;  // no correspondence: Pt1 = 0, best = -1
  const double inv = 1.0 / den;
  e.Pt1[n] = s * inv;
  e.sumLogDen += std::log(den);
  const Eigen::Index D = X.cols();
  std::array<double, 3> xs{};
  for (Eigen::Index d = 0; d < D; ++d) xs[d] = X(n, d) * inv;
  for (Eigen::Index j = 0; j < count; ++j) {
    const int m = idx[j];
    e.P1[m] += k[j] * inv;
    for (Eigen::Index d = 0; d < D; ++d) e.PX(m, d) += k[j] * xs[d];
  }
  if (wantBest && count > 0) {
    Eigen::Index j = 0;
    const double kmax = Eigen::Map<const Eigen::ArrayXd>(k, count).maxCoeff(&j);
    e.best[n] = idx[j];
    e.bestP[n] = kmax * inv;
  }
}

// Uniform grid over T with cubic cells of size h (D <= 3; unused axes have one cell).
struct Grid {
  std::array<double, 3> lo{};
  double h = 1;
  std::array<long, 3> dims{1, 1, 1};
  std::vector<int> start;  // cell -> first entry in order (size cells + 1)
  std::vector<int> order;  // centroid ids sorted by cell

  void cellOf(const double* p, Eigen::Index D, std::array<long, 3>& c) const {
    for (Eigen::Index d = 0; d < 3; ++d) c[d] = d < D ? static_cast<long>(std::floor((p[d] - lo[d]) / h)) : 0;
  }
  long flat(long i, long j, long k) const { return (k * dims[1] + j) * dims[0] + i; }
};

Grid buildGrid(const PointSet& T, double r) {
  const Eigen::Index M = T.rows(), D = T.cols();
  Grid g;
  const Eigen::RowVectorXd lo = T.colwise().minCoeff(), hi = T.colwise().maxCoeff();
  // Cap the cell count at ~4 M cells (tiny sigma): larger cells only add candidates.
  double extentVolume = 1;
  for (Eigen::Index d = 0; d < D; ++d) extentVolume *= std::max(hi[d] - lo[d], 1e-300);
  const double maxCells = std::max(64.0, 4.0 * static_cast<double>(M));
  g.h = std::max(r, std::pow(extentVolume / maxCells, 1.0 / static_cast<double>(D)));
  for (Eigen::Index d = 0; d < D; ++d) {
    g.lo[d] = lo[d];
    g.dims[d] = static_cast<long>(std::floor((hi[d] - lo[d]) / g.h)) + 1;
  }
  const long cells = g.dims[0] * g.dims[1] * g.dims[2];
  std::vector<long> cellOfPoint(static_cast<std::size_t>(M));
  g.start.assign(static_cast<std::size_t>(cells) + 1, 0);
  for (Eigen::Index m = 0; m < M; ++m) {
    std::array<long, 3> c{};
    std::array<double, 3> p{};
    for (Eigen::Index d = 0; d < D; ++d) p[d] = T(m, d);
    g.cellOf(p.data(), D, c);
    for (int d = 0; d < 3; ++d) c[d] = std::clamp(c[d], 0L, g.dims[d] - 1);
    cellOfPoint[m] = g.flat(c[0], c[1], c[2]);
    ++g.start[cellOfPoint[m] + 1];
  }
  for (long i = 0; i < cells; ++i) g.start[i + 1] += g.start[i];
  g.order.resize(static_cast<std::size_t>(M));
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (Eigen::Index m = 0; m < M; ++m) g.order[fill[cellOfPoint[m]]++] = static_cast<int>(m);
  return g;
}

// Calls f(cellBegin, cellEnd) for the cells within one cell of x's cell (the cells that can
// hold centroids closer than r <= h).
template <class F>
void forNeighbourCells(const Grid& g, const double* x, Eigen::Index D, F&& f) {
  std::array<long, 3> c{}, lo{}, hi{};
  g.cellOf(x, D, c);
  for (int d = 0; d < 3; ++d) {
    lo[d] = std::max(c[d] - 1, 0L);
    hi[d] = std::min(c[d] + 1, g.dims[d] - 1);
    if (lo[d] > hi[d]) return;
  }
  for (long k = lo[2]; k <= hi[2]; ++k)
    for (long j = lo[1]; j <= hi[1]; ++j) {
      const long a = g.flat(lo[0], j, k), b = g.flat(hi[0], j, k);
      f(g.start[a], g.start[b + 1]);
    }
}

}  // namespace

double cpdOutlierConstant(int D, int M, int N, double sigma2, double w) {
  return std::pow(2 * kPi * sigma2, 0.5 * D) * w / (1 - w) * static_cast<double>(M) / static_cast<double>(N);
}

EStep cpdEStep(const PointSet& X, const PointSet& T, double sigma2, double w, double truncation, bool wantBest) {
  const Eigen::Index N = X.rows(), M = T.rows(), D = X.cols();
  EStep e;
  e.P1 = Eigen::VectorXd::Zero(M);
  e.Pt1 = Eigen::VectorXd::Zero(N);
  e.PX = Eigen::MatrixXd::Zero(M, D);
  if (wantBest) {
    e.best = Eigen::VectorXi::Constant(N, -1);
    e.bestP = Eigen::VectorXd::Zero(N);
  }
  const double c = cpdOutlierConstant(static_cast<int>(D), static_cast<int>(M), static_cast<int>(N), sigma2, w);
  const double k2 = -0.5 / sigma2;

  bool useGrid = truncation > 0 && truncation < 1;
  Grid g;
  double r2 = 0;
  if (useGrid) {
    // Relative to the denominator's floor c as well, so a dropped term is below truncation
    // times its point's denominator.
    const double cut = c > 0 ? truncation * std::min(1.0, c) : truncation;
    r2 = 2 * sigma2 * std::log(1 / cut);
    g = buildGrid(T, std::sqrt(r2));
    double candidates = 0;
    for (Eigen::Index n = 0; n < N; ++n) {
      std::array<double, 3> x{};
      for (Eigen::Index d = 0; d < D; ++d) x[d] = X(n, d);
      forNeighbourCells(g, x.data(), D, [&](int a, int b) { candidates += b - a; });
    }
    useGrid = candidates < kGridShare * static_cast<double>(M) * static_cast<double>(N);
  }
  e.grid = useGrid;

  if (!useGrid) {
    // Blocks of B data points: their kernel columns K (M x B) are written once and read once,
    // by one product [P1 PX] += K diag(1/den) [1 X_b]. Exponents are bounded below at -700
    // (exp = 1e-304) so that underflow never goes through slow subnormal arithmetic.
    constexpr Eigen::Index B = 32;
    Eigen::MatrixXd K(M, B), Xs(B, D + 1), acc = Eigen::MatrixXd::Zero(M, D + 1);
    for (Eigen::Index n0 = 0; n0 < N; n0 += B) {
      const Eigen::Index nb = std::min(B, N - n0);
      for (Eigen::Index j = 0; j < nb; ++j) {
        const Eigen::Index n = n0 + j;
        auto k = K.col(j).array();
        if (D == 3)
          k = (((T.col(0).array() - X(n, 0)).square() + (T.col(1).array() - X(n, 1)).square() +
                (T.col(2).array() - X(n, 2)).square()) * k2).max(-700.0);
        else
          k = (((T.col(0).array() - X(n, 0)).square() + (T.col(1).array() - X(n, 1)).square()) * k2).max(-700.0);
        fastExpInPlace(K.col(j).data(), M);
        const double sum = k.sum(), den = sum + c;
        const double inv = den > 0 ? 1.0 / den : 0.0;
        e.Pt1[n] = sum * inv;
        if (den > 0) e.sumLogDen += std::log(den);
        Xs(j, 0) = inv;
        for (Eigen::Index d = 0; d < D; ++d) Xs(j, d + 1) = X(n, d) * inv;
        if (wantBest) {
          Eigen::Index m = 0;
          const double kmax = k.maxCoeff(&m);
          e.best[n] = den > 0 ? static_cast<int>(m) : -1;
          e.bestP[n] = kmax * inv;
        }
      }
      acc.noalias() += K.leftCols(nb) * Xs.topRows(nb);
    }
    e.P1 = acc.col(0);
    e.PX = acc.rightCols(D);
    e.pairs = static_cast<double>(M) * static_cast<double>(N);
  } else {
    // Centroid coordinates in grid order, one array per axis, so that a run of cells is one
    // contiguous, vectorisable distance loop.
    std::array<std::vector<double>, 3> tg;
    for (Eigen::Index d = 0; d < D; ++d) {
      tg[d].resize(static_cast<std::size_t>(M));
      for (Eigen::Index i = 0; i < M; ++i) tg[d][i] = T(g.order[static_cast<std::size_t>(i)], d);
    }
    std::vector<double> d2(static_cast<std::size_t>(M)), val(static_cast<std::size_t>(M));
    std::vector<int> idx(static_cast<std::size_t>(M));
    for (Eigen::Index n = 0; n < N; ++n) {
      std::array<double, 3> x{};
      for (Eigen::Index d = 0; d < D; ++d) x[d] = X(n, d);
      long count = 0;
      forNeighbourCells(g, x.data(), D, [&](int a, int b) {
        for (int i = a; i < b; ++i) d2[i - a] = (tg[0][i] - x[0]) * (tg[0][i] - x[0]) + (tg[1][i] - x[1]) * (tg[1][i] - x[1]);
        if (D == 3)
          for (int i = a; i < b; ++i) d2[i - a] += (tg[2][i] - x[2]) * (tg[2][i] - x[2]);
        for (int i = a; i < b; ++i)
          if (d2[i - a] < r2) {
            idx[count] = g.order[static_cast<std::size_t>(i)];
            val[count++] = d2[i - a] * k2;
          }
      });
      fastExpInPlace(val.data(), count);
      e.pairs += static_cast<double>(count);
      accumulate(e, X, n, c, val.data(), idx.data(), count, wantBest);
    }
  }
  e.Np = e.P1.sum();
  return e;
}

Eigen::MatrixXd cpdPosterior(const PointSet& X, const PointSet& T, double sigma2, double w) {
  const Eigen::Index N = X.rows(), M = T.rows();
  const double c = cpdOutlierConstant(static_cast<int>(X.cols()), static_cast<int>(M), static_cast<int>(N), sigma2, w);
  Eigen::MatrixXd P(M, N);
  for (Eigen::Index n = 0; n < N; ++n) {
    P.col(n) = ((T.rowwise() - X.row(n)).rowwise().squaredNorm() * (-0.5 / sigma2)).array().exp().matrix();
    const double den = P.col(n).sum() + c;
    P.col(n) = den > 0 ? Eigen::VectorXd(P.col(n) / den) : Eigen::VectorXd::Zero(M);
  }
  return P;
}

}  // namespace orosim::registration
