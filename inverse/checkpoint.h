// Checkpoints of an inverse run: everything a run needs to continue after an interruption
// exactly as if it had not stopped (docs/inverse.md): the coupled model's whole state
// (model::CoupledModel::Snapshot: FE positions, velocities, pressure and coupling
// multipliers, the converged force and tangent the next step starts from, the Simbody q, u
// and z, the activations, the time), the controller's history (the previous step's
// activations) and named blocks of numbers of the caller (e.g. the output rows so far).
//
// File: a little-endian binary archive, "OROSIM-INVERSE-CHECKPOINT" and a format version, a
// fingerprint string (what the run was started with: the caller composes it; a resume with
// another fingerprint is an InputError naming both), then the sections. Written atomically
// (core::writeFileAtomicBinary): a crash while writing leaves the previous checkpoint.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "src/model/coupled_model.h"

namespace orosim::inverse {

struct ControllerState {
  std::vector<double> aPrev;  // the previous step's activations
  int steps = 0;              // controlled steps taken
};

struct Checkpoint {
  std::string fingerprint;
  model::CoupledModel::Snapshot model;
  ControllerState controller;
  std::map<std::string, std::vector<double>> blocks;  // the caller's numbers
  std::map<std::string, std::vector<std::string>> texts;
};

void writeCheckpoint(const std::string& path, const Checkpoint& c);
// Throws InputError naming the file for a missing, truncated or foreign file, or one whose
// fingerprint differs from `expectedFingerprint` (unless that is empty).
Checkpoint readCheckpoint(const std::string& path, const std::string& expectedFingerprint = "");

}  // namespace orosim::inverse
