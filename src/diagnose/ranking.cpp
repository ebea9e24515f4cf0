#include "src/diagnose/ranking.h"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "src/core/error.h"

namespace orosim::diagnose {

namespace {
// W-projection of s off the columns of Ja: s - Ja (Ja' W Ja + lambda I)^-1 Ja' W s; with
// lambda = 0 a rank-deficient Ja is handled by a least-squares solve (column-pivoted QR of
// W^1/2 Ja).
Eigen::VectorXd project(const Eigen::MatrixXd& Ja, const Eigen::VectorXd& w, double lambda, const Eigen::VectorXd& s) {
  if (Ja.cols() == 0) return s;
  if (lambda > 0) {
    const Eigen::MatrixXd N = Ja.transpose() * w.asDiagonal() * Ja + lambda * Eigen::MatrixXd::Identity(Ja.cols(), Ja.cols());
    return s - Ja * N.ldlt().solve(Ja.transpose() * w.asDiagonal() * s);
  }
  const Eigen::VectorXd sw = w.cwiseSqrt();
  const Eigen::MatrixXd A = sw.asDiagonal() * Ja;
  const Eigen::VectorXd c = A.colPivHouseholderQr().solve(sw.cwiseProduct(s));
  return s - Ja * c;
}
}  // namespace

std::vector<CandidateScore> rankCandidates(const RankingInput& in, const std::vector<Candidate>& candidates,
                                           double confoundCosine) {
  RankingBlock b;
  b.residual = in.residual;
  b.activationSensitivity = in.activationSensitivity;
  b.weights = in.weights;
  std::vector<std::string> names;
  for (const Candidate& c : candidates) {
    names.push_back(c.name);
    b.signatures.push_back(c.signature);
  }
  return rankCandidates(std::vector<RankingBlock>{b}, names, in.lambda, confoundCosine);
}

std::vector<CandidateScore> rankCandidates(const std::vector<RankingBlock>& blocks, const std::vector<std::string>& names,
                                           double lambda, double confoundCosine) {
  if (blocks.empty()) throw InputError("candidate ranking: empty residual");
  if (!(lambda >= 0)) throw InputError("candidate ranking: lambda must be non-negative");
  const std::size_t nc = names.size();
  // Per candidate: projected signature energy e, unprojected e0, correlation g with the
  // residual, and the cross products of projected signatures (for the confounding).
  std::vector<double> e(nc, 0.0), e0(nc, 0.0), g(nc, 0.0);
  Eigen::MatrixXd cross = Eigen::MatrixXd::Zero(Eigen::Index(nc), Eigen::Index(nc));
  for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
    const RankingBlock& b = blocks[bi];
    const Eigen::Index m = b.residual.size();
    const std::string where = blocks.size() > 1 ? " (block " + std::to_string(bi) + ")" : "";
    const Eigen::MatrixXd& Ja = b.activationSensitivity;
    if (m == 0) throw InputError("candidate ranking: empty residual" + where);
    if (Ja.cols() > 0 && Ja.rows() != m)
      throw InputError("candidate ranking: the activation sensitivity has " + std::to_string(Ja.rows()) + " rows for " +
                       std::to_string(m) + " observations" + where);
    const Eigen::VectorXd w = b.weights.size() ? b.weights : Eigen::VectorXd::Ones(m);
    if (w.size() != m)
      throw InputError("candidate ranking: " + std::to_string(w.size()) + " weights for " + std::to_string(m) + " observations" + where);
    if ((w.array() < 0).any() || !w.allFinite()) throw InputError("candidate ranking: weights must be finite and non-negative" + where);
    if (!b.residual.allFinite() || !Ja.allFinite()) throw InputError("candidate ranking: non-finite residual or sensitivity" + where);
    if (b.signatures.size() != nc)
      throw InputError("candidate ranking: " + std::to_string(b.signatures.size()) + " signatures for " + std::to_string(nc) +
                       " candidates" + where);
    std::vector<Eigen::VectorXd> perp(nc);
    for (std::size_t k = 0; k < nc; ++k) {
      const Eigen::VectorXd& s = b.signatures[k];
      if (s.size() != m)
        throw InputError("candidate ranking: candidate '" + names[k] + "' has a signature of " + std::to_string(s.size()) +
                         " entries for " + std::to_string(m) + " observations" + where);
      if (!s.allFinite()) throw InputError("candidate ranking: candidate '" + names[k] + "': non-finite signature" + where);
      perp[k] = project(Ja, w, lambda, s);
      e0[k] += s.dot(w.cwiseProduct(s));
      g[k] += perp[k].dot(w.cwiseProduct(b.residual));
    }
    for (std::size_t i = 0; i < nc; ++i)
      for (std::size_t j = 0; j < nc; ++j) cross(Eigen::Index(i), Eigen::Index(j)) += perp[i].dot(w.cwiseProduct(perp[j]));
  }
  std::vector<CandidateScore> out;
  for (std::size_t k = 0; k < nc; ++k) {
    e[k] = cross(Eigen::Index(k), Eigen::Index(k));
    CandidateScore s;
    s.name = names[k];
    s.absorbed = e0[k] > 0 ? std::clamp(1 - e[k] / e0[k], 0.0, 1.0) : 1.0;
    if (e[k] > 1e-24 * std::max(e0[k], 1e-300)) {
      s.score = g[k] * g[k] / e[k];
      s.theta = g[k] / e[k];
    }
    out.push_back(s);
  }
  for (std::size_t i = 0; i < nc; ++i)
    for (std::size_t j = 0; j < nc; ++j) {
      if (i == j) continue;
      const double ni = std::sqrt(e[i]), nj = std::sqrt(e[j]);
      if (!(ni > 0 && nj > 0)) continue;
      if (std::abs(cross(Eigen::Index(i), Eigen::Index(j))) / (ni * nj) > confoundCosine) out[i].confoundedWith.push_back(out[j].name);
    }
  std::stable_sort(out.begin(), out.end(), [](const CandidateScore& a, const CandidateScore& b) { return a.score > b.score; });
  return out;
}

}  // namespace orosim::diagnose
