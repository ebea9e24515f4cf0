// The stages of the main job as functions: each subcommand (`orosim register`, `motion`,
// `inverse`, `acoustics`) fills one of these from its options and runs it; `orosim run`
// fills them from its config file. Options and outputs: each command's --help and docs/.
#pragma once
#include <string>
#include <vector>

#include "acoustics/glottis.h"
#include "src/motion/spatial_average.h"

namespace orosim::cli {

struct InverseJob {
  std::string model, targets, out, qp = "ipopt", gravity = "upright", weights, keyFrames, keyTimes, dampingForm = "rate",
              interpolation = "cubic";
  double step = 0.01, duration = 0, wm = -1, wa = -1, wd = -1, tolerance = -1;
  int every = 1, checkpointEvery = 10, stopAfter = 0, maxIterations = 0;
  bool resume = false, contact = false;
  std::vector<std::string> exciterWeights;
};
int runInverse(const InverseJob& job);

struct AcousticsJob {
  std::string area, run, out, truth;
  double duration = 0, tension = acoustics::GlottisParams{}.tension, ps = 800, f0 = 0, areaFloor = 1.0;
};
int runAcoustics(const AcousticsJob& job);

struct MotionJob {
  std::string speaker, model, out, interpolation = "linear", source = "fields", jawBody = "mandible";
  bool noJaw = false, linearFit = false;
  std::string harp = "chain";  // chain or sweep (motion::TaggedMotionOptions::harpSweep)
  double harpGate = 0;
  int stride = 3;
  int points = 40;
  bool left = false, keyFrames = false;
  double radius = motion::kDefaultAveragingRadiusMm;
};
int runMotion(const MotionJob& job);

struct RegisterJob {
  std::string templ = "data/template", speaker, out;
  double tolerance = -1;
  bool noOrientationSearch = false;
};
int runRegister(const RegisterJob& job);

}  // namespace orosim::cli
