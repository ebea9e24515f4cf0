// Ranking candidate model extensions against a residual (issue 11, step 3), as in
// REFERENCE-NOTES: each candidate k has a signature s_k = dy/dtheta_k, the linearised change
// of the stacked observations y (tracked coordinates over time, areas, formants) per unit
// of its parameter. What re-fitted activations can reproduce is projected out first,
//   s_perp = (I - Ja (Ja' W Ja + lambda I)^-1 Ja' W) s_k,
// Ja the observations' sensitivity to the activations, W a diagonal weight; the score is
//   T_k = (s_perp' W r)^2 / (s_perp' W s_perp),
// the residual energy (in W) that the candidate alone explains beyond the activations, and
// theta_k = s_perp' W r / (s_perp' W s_perp) its least-squares amplitude. Candidates whose
// projected signatures have |cos_W| > `confoundCosine` are reported as confounded with each
// other. The score's null (its distribution when the model lacks nothing) comes from a
// bootstrap of the base model with noise; that calibration is not here.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

namespace orosim::diagnose {

struct Candidate {
  std::string name;
  Eigen::VectorXd signature;  // dy/dtheta, one entry per stacked observation
};

struct RankingInput {
  Eigen::VectorXd residual;               // r = y_model - y_measured, stacked
  Eigen::MatrixXd activationSensitivity;  // Ja: observations x activation parameters (may have 0 columns)
  Eigen::VectorXd weights;                // diagonal of W (empty: all 1)
  double lambda = 0;                      // ridge on the activation re-fit (>= 0)
};

struct CandidateScore {
  std::string name;
  double score = 0;     // T_k
  double theta = 0;     // least-squares amplitude of the candidate beyond the activations
  double absorbed = 0;  // share of the signature's W-energy the activations can reproduce (0..1)
  std::vector<std::string> confoundedWith;
};

// Scores sorted from the highest. Throws InputError on sizes that disagree, negative
// weights or lambda, or non-finite entries.
std::vector<CandidateScore> rankCandidates(const RankingInput& in, const std::vector<Candidate>& candidates,
                                           double confoundCosine = 0.9);

// The same when the observations fall into blocks with activations of their own (the steps
// of an inverse run: each step re-fits its activations to its targets), i.e. with Ja block-
// diagonal: each block's signatures are projected with its own Ja, and the scores,
// amplitudes, absorbed shares and confounding are those of the stacked projected signatures
// (equal to rankCandidates with the block-diagonal Ja written out, at a block's cost).
struct RankingBlock {
  Eigen::VectorXd residual;
  Eigen::MatrixXd activationSensitivity;  // this block's Ja (may have 0 columns)
  Eigen::VectorXd weights;                // empty: all 1
  std::vector<Eigen::VectorXd> signatures;  // one per candidate name, in that order
};
std::vector<CandidateScore> rankCandidates(const std::vector<RankingBlock>& blocks, const std::vector<std::string>& names,
                                           double lambda = 0, double confoundCosine = 0.9);

}  // namespace orosim::diagnose
