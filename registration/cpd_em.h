// The EM loop shared by the CPD variants (internal to registration/): E-step, objective,
// convergence test, M-step, in normalised coordinates.
#pragma once
#include <cmath>
#include <limits>
#include <string>

#include "registration/cpd.h"
#include "src/core/error.h"

namespace orosim::registration::detail {

// InputError naming `what` for bad point sets or options.
void validateCpd(const PointSet& X, const PointSet& Y, const CpdOptions& o, const std::string& what);
// sum_{n,m} |x_n - y_m|^2 / (D M N) in O(M + N).
double initialSigma2(const PointSet& X, const PointSet& Y);
// Initial sigma2 in normalised units from the options or the data.
double startSigma2(const PointSet& Xn, const PointSet& Yn, const CpdOptions& o, const Normalisation& nz);
// The sets in normalised coordinates and the starting variance (normalised units): what
// every variant begins with, after validateCpd.
struct Problem {
  Normalisation nz;
  PointSet Xn, Yn;
  double sigma2 = 0;
};
Problem prepare(const PointSet& X, const PointSet& Y, const CpdOptions& o, const std::string& what);
// Final E-step for the reported probabilities; converts sigma2 to input units.
void finishStats(CpdStats& st, const PointSet& Xn, const PointSet& T, double sigma2, const CpdOptions& o,
                 const Normalisation& nz);

// mstep(const EStep& e, PointSet& T, double& sigma2) updates the centroids and the variance and
// returns the regularisation term of the objective at the new parameters (0 for rigid/affine).
template <class MStep>
CpdStats runEm(const PointSet& X, PointSet& T, double& sigma2, const CpdOptions& o, MStep&& mstep) {
  CpdStats st;
  st.stop = "max iterations";
  const double halfND = 0.5 * static_cast<double>(X.rows() * X.cols());
  double L = std::numeric_limits<double>::quiet_NaN(), reg = 0;
  while (st.iterations < o.maxIterations) {
    const EStep e = cpdEStep(X, T, sigma2, o.w, o.truncation);
    if (!(e.Np > 0)) throw NumericalError("CPD: no data point has a correspondence (sigma2 " + std::to_string(sigma2) +
                                          ", w " + std::to_string(o.w) + ")");
    const double Lnew = -e.sumLogDen + halfND * std::log(sigma2) + reg;
    const bool small = std::isfinite(L) && std::abs(Lnew - L) <= o.tolerance * std::abs(Lnew);
    L = Lnew;
    reg = mstep(e, T, sigma2);
    ++st.iterations;
    if (!std::isfinite(sigma2)) throw NumericalError("CPD: sigma2 became non-finite at iteration " +
                                                     std::to_string(st.iterations));
    if (sigma2 <= o.minSigma2) {
      sigma2 = o.minSigma2;
      st.converged = true;
      st.stop = "sigma2 floor";
      break;
    }
    if (small) {
      st.converged = true;
      st.stop = "tolerance";
      break;
    }
  }
  st.negLogLikelihood = L;
  return st;
}

}  // namespace orosim::registration::detail
