// Speaker datasets: what a lab (or `orosim phantom`) provides for one speaker and utterance,
// as a directory with a manifest. Format (docs/dataset.md): manifest.json names the TF1
// surfaces (mm), the time of every time frame (TF), the key TFs of each phoneme, and the
// tagged-MRI motion as one displacement field T(1->n) per TF on a voxel grid (NIfTI vector
// images, mm), with optional cine volumes. Paths are relative to the dataset directory.
// A `truth/` folder (phantoms only) is never read here.
#pragma once
#include <map>
#include <string>
#include <vector>

namespace orosim::core {

struct SpeakerDataset {
  std::string dir;       // the dataset directory
  std::string manifest;  // DIR/manifest.json
  std::string name;
  std::string utterance;
  std::vector<double> times;        // s, one per TF (TF n is times[n - 1]), increasing
  std::map<std::string, int> keyFrames;  // phoneme -> TF (1-based)
  std::map<std::string, std::string> surfaces;  // component -> absolute path (mm)
  std::vector<std::string> partialSurfaces;     // components segmented only in part (bones)
  std::vector<std::string> motionFields;        // absolute paths, one per TF: T(1->n)
  std::string motionMask;                       // absolute path or ""
  double motionNoise = -1;                      // mm, when the provider states it
  std::vector<std::string> cineVolumes;         // absolute paths, one per TF, or empty
  std::vector<std::string> cineIsotropic;       // optional: isotropic super-resolution cine volumes, one per TF
  std::string tagged;                           // optional: tagged-slice description (dataset_tagged.h) or ""
  std::string jawPoints;                        // optional: lower-lip/chin point trajectories (CSV, mm) or ""
  std::vector<std::string> airwaySurfaces;      // optional: the segmented airway at every TF (mm), or empty
  std::string airwayAreaFunction;               // optional: their area functions (CSV, docs/acoustics.md) or ""
  int numFrames() const { return static_cast<int>(times.size()); }
};

// The components every dataset must have.
const std::vector<std::string>& requiredSurfaces();

// Reads and checks the manifest: format and version, unit "mm", every required surface,
// TF times increasing, key TFs within range, one motion field per TF (and one cine volume
// per TF when any), every referenced file present. Errors name the manifest and the key.
SpeakerDataset readDataset(const std::string& dir);

// Opens the data: surfaces readable with a size plausible for mm (a tongue 1000x too small
// or too large is an error naming the file and the size found), motion fields with 3
// components on one common grid with finite values (the first NaN voxel is named), the
// mask and cine volumes on consistent grids. Throws InputError on the first problem.
void validateDatasetData(const SpeakerDataset& d);

// Writes DIR/manifest.json (atomically) for `d`, whose paths may be absolute (inside DIR)
// or relative to DIR.
void writeDatasetManifest(const SpeakerDataset& d, const std::string& dir);

}  // namespace orosim::core
