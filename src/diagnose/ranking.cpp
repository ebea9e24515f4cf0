#include "src/diagnose/ranking.h"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "src/core/error.h"

namespace orosim::diagnose {

std::vector<CandidateScore> rankCandidates(const RankingInput& in, const std::vector<Candidate>& candidates,
                                           double confoundCosine) {
  const Eigen::Index m = in.residual.size();
  const Eigen::MatrixXd& Ja = in.activationSensitivity;
  if (m == 0) throw InputError("candidate ranking: empty residual");
  if (Ja.cols() > 0 && Ja.rows() != m)
    throw InputError("candidate ranking: the activation sensitivity has " + std::to_string(Ja.rows()) + " rows for " +
                     std::to_string(m) + " observations");
  const Eigen::VectorXd w = in.weights.size() ? in.weights : Eigen::VectorXd::Ones(m);
  if (w.size() != m) throw InputError("candidate ranking: " + std::to_string(w.size()) + " weights for " + std::to_string(m) + " observations");
  if ((w.array() < 0).any() || !w.allFinite()) throw InputError("candidate ranking: weights must be finite and non-negative");
  if (!(in.lambda >= 0)) throw InputError("candidate ranking: lambda must be non-negative");
  if (!in.residual.allFinite() || !Ja.allFinite()) throw InputError("candidate ranking: non-finite residual or sensitivity");
  // P s = s - Ja (Ja' W Ja + lambda I)^-1 Ja' W s. With lambda = 0 a rank-deficient Ja is
  // handled by a least-squares solve (column-pivoted QR of W^1/2 Ja).
  const Eigen::VectorXd sw = w.cwiseSqrt();
  auto project = [&](const Eigen::VectorXd& s) -> Eigen::VectorXd {
    if (Ja.cols() == 0) return s;
    if (in.lambda > 0) {
      const Eigen::MatrixXd N = Ja.transpose() * w.asDiagonal() * Ja + in.lambda * Eigen::MatrixXd::Identity(Ja.cols(), Ja.cols());
      return s - Ja * N.ldlt().solve(Ja.transpose() * w.asDiagonal() * s);
    }
    const Eigen::MatrixXd A = sw.asDiagonal() * Ja;
    const Eigen::VectorXd c = A.colPivHouseholderQr().solve(sw.cwiseProduct(s));
    return s - Ja * c;
  };
  std::vector<Eigen::VectorXd> perp;
  std::vector<CandidateScore> out;
  for (const Candidate& c : candidates) {
    if (c.signature.size() != m)
      throw InputError("candidate ranking: candidate '" + c.name + "' has a signature of " + std::to_string(c.signature.size()) +
                       " entries for " + std::to_string(m) + " observations");
    if (!c.signature.allFinite()) throw InputError("candidate ranking: candidate '" + c.name + "': non-finite signature");
    const Eigen::VectorXd p = project(c.signature);
    const double e = p.dot(w.cwiseProduct(p)), e0 = c.signature.dot(w.cwiseProduct(c.signature));
    CandidateScore s;
    s.name = c.name;
    s.absorbed = e0 > 0 ? std::clamp(1 - e / e0, 0.0, 1.0) : 1.0;
    if (e > 1e-24 * std::max(e0, 1e-300)) {
      const double g = p.dot(w.cwiseProduct(in.residual));
      s.score = g * g / e;
      s.theta = g / e;
    }
    perp.push_back(p);
    out.push_back(s);
  }
  for (std::size_t i = 0; i < perp.size(); ++i)
    for (std::size_t j = 0; j < perp.size(); ++j) {
      if (i == j) continue;
      const double ni = std::sqrt(perp[i].dot(w.cwiseProduct(perp[i]))), nj = std::sqrt(perp[j].dot(w.cwiseProduct(perp[j])));
      if (!(ni > 0 && nj > 0)) continue;
      if (std::abs(perp[i].dot(w.cwiseProduct(perp[j]))) / (ni * nj) > confoundCosine) out[i].confoundedWith.push_back(out[j].name);
    }
  std::stable_sort(out.begin(), out.end(), [](const CandidateScore& a, const CandidateScore& b) { return a.score > b.score; });
  return out;
}

}  // namespace orosim::diagnose
