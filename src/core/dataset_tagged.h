// The tagged-MRI slices of a speaker dataset (docs/dataset.md, "tagged"): SPAMM-tagged 2D
// slices in sagittal, coronal and axial orientations, each acquired with two tag directions,
// over the tagged frames of the utterance (TF1 = tagging). DIR/tagged/tagged.json describes
// them; each (slice, tag direction) is one NIfTI file of one 2D slice (nz = 1) whose
// components are the tagged frames (frame f = component f), the slice's pixel -> world mm
// map in its affine. The tagged frames may be finer in time than the TFs (`tf_frames` gives
// the tagged frame of every TF). Paths are relative to the dataset directory.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "src/core/nifti.h"

namespace orosim::core {

struct TaggedDirection {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // unit, in the slice plane
  double spacing = 6.0;                                   // mm, tag period
  std::string file;                                       // absolute path
};

struct TaggedSlice {
  std::string name;
  std::string orientation;  // sagittal, coronal or axial
  std::vector<TaggedDirection> tags;  // two
};

struct TaggedSeries {
  std::string path;              // the description file
  std::vector<double> times;     // s after tagging, one per tagged frame (times[0] = 0)
  std::vector<int> tfFrames;     // tagged frame (0-based) of each TF
  std::vector<double> flipAngles{45.0, 45.0};  // degrees (informative)
  double t1 = 1.0;               // s, effective T1 of the tag fading (informative)
  double noiseSigma = -1;        // Rician sigma relative to tissue, when stated
  std::vector<TaggedSlice> slices;
  int numFrames() const { return static_cast<int>(times.size()); }
};

// Reads and checks tagged.json: format, version, unit mm, times increasing from 0, one tagged
// frame per TF (`numTfs`) in range and increasing, slices with a known orientation and two
// tag directions, unit directions, positive spacings, files present. Errors name the file
// and key.
TaggedSeries readTaggedSeries(const std::string& path, const std::string& datasetDir, int numTfs);
// Opens every slice file: a 2D scalar slice (nz = 1) with one component per tagged frame,
// finite, both tag directions of a slice on one pixel grid, each tag direction in the
// slice's plane. InputError naming the file otherwise.
void validateTaggedSeries(const TaggedSeries& s);
// Frame f of one slice file (a 1-component image with the file's geometry).
Image taggedFrame(const Image& file, int frame);
// Writes the description (atomically); file paths absolute inside `datasetDir` or relative.
void writeTaggedSeries(const TaggedSeries& s, const std::string& path, const std::string& datasetDir);

}  // namespace orosim::core
