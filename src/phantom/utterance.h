// A ground-truth activation pattern for an utterance: per phoneme a key time frame and the
// exciters active for it, each as a smooth (raised-cosine) pulse that leads the key TF, as
// muscle activity leads the motion it causes. The default is /@-gis/ with the active
// muscles of the second seed's Table 1 and the key TFs of the first seed (8, 10, 14, 23 of
// 26 TFs).
#pragma once
#include <map>
#include <string>
#include <vector>

namespace orosim::phantom {

struct PhonemeTarget {
  std::string symbol;                     // "@", "g", "i", "s"
  int keyFrame = 1;                       // TF (1-based) where the phoneme is reached
  std::map<std::string, double> levels;   // exciter -> peak activation in [0, 1]
};

struct Utterance {
  std::string text = "@-gis";
  int frames = 26;
  double framePeriod = 1.0 / 26;  // s between TFs (26 TFs over about one second)
  double leadFrames = 1.5;        // pulse peak this many TFs before the key TF
  double widthFrames = 3.0;       // half-width of each pulse, in TFs
  std::vector<PhonemeTarget> phonemes;

  double frameTime(int tf) const { return (tf - 1) * framePeriod; }  // TF 1 at t = 0
  double duration() const { return frameTime(frames); }
  // Activation of each named exciter at time t (max over the phonemes' pulses; 0 for
  // exciters no phoneme uses). Names not in `exciters` are ignored.
  std::vector<double> activationsAt(const std::vector<std::string>& exciters, double t) const;
  // Every exciter the pattern uses.
  std::vector<std::string> exciterNames() const;
};

// /@-gis/: the table's muscle groups map to the template's exciters (TRANS -> TRANSA/M/P,
// VERT -> VERTA/M/P), tongue exciters at `tongueLevel`, jaw exciters at `jawLevel`.
Utterance agisUtterance(double tongueLevel = 0.1, double jawLevel = 0.05);
// The same pattern compressed to `frames` TFs (key TFs scaled proportionally, at least one
// TF apart), for quick phantoms.
Utterance compressUtterance(const Utterance& u, int frames, double framePeriod);

// Activations of a model's exciters at time t when the bilateral ones may be split into
// NAME_L / NAME_R (as muscles::ExciterSet::splitBilateral names them): a split exciter takes
// NAME's level x (1 + asymmetry) on the left and x (1 - asymmetry) on the right, capped at
// 1; other names take their own level.
std::vector<double> sidedActivations(const Utterance& u, const std::vector<std::string>& exciters, double asymmetry, double t);

// Checks levels are in [0, 1], key TFs in range and increasing, and the timing positive.
void validateUtterance(const Utterance& u);

}  // namespace orosim::phantom
