#include "src/core/dataset_tagged.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "src/core/atomic_file.h"
#include "src/core/error.h"
#include "src/core/json_text.h"
#include "src/core/text_input.h"

namespace orosim::core {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "orosim-tagged-slices";

[[noreturn]] void fail(const std::string& file, const std::string& key, const std::string& what) {
  throw InputError(file + ": '" + key + "': " + what);
}

const json& member(const json& j, const std::string& key, const std::string& file, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) fail(file, where.empty() ? key : where + "." + key, "missing");
  return j.at(key);
}

double number(const json& j, const std::string& file, const std::string& key) {
  if (!j.is_number()) fail(file, key, "expected a number");
  return j.get<double>();
}

}  // namespace

TaggedSeries readTaggedSeries(const std::string& path, const std::string& dir, int numTfs) {
  if (!fs::is_regular_file(path)) throw InputError(path + ": missing (the dataset's tagged-slice description)");
  const json j = parseJsonText<json>(readFileBytes(path), path);
  TaggedSeries s;
  s.path = path;
  if (member(j, "format", path, "") != kFormat) fail(path, "format", std::string("expected \"") + kFormat + "\"");
  if (!member(j, "version", path, "").is_number_integer() || j["version"].get<int>() != 1) fail(path, "version", "expected 1");
  if (member(j, "unit", path, "") != "mm") fail(path, "unit", "expected \"mm\"");
  const json& times = member(j, "times_s", path, "");
  if (!times.is_array() || times.size() < 2) fail(path, "times_s", "expected at least 2 tagged frame times in seconds");
  for (std::size_t i = 0; i < times.size(); ++i) {
    s.times.push_back(number(times[i], path, "times_s[" + std::to_string(i) + "]"));
    if (i == 0 && s.times[0] != 0) fail(path, "times_s[0]", "the first tagged frame is the tagging (t = 0)");
    if (i > 0 && !(s.times[i] > s.times[i - 1])) fail(path, "times_s[" + std::to_string(i) + "]", "times must increase");
  }
  const json& tf = member(j, "tf_frames", path, "");
  if (!tf.is_array() || static_cast<int>(tf.size()) != numTfs)
    fail(path, "tf_frames", "expected one tagged frame per TF (" + std::to_string(numTfs) + ")");
  for (std::size_t i = 0; i < tf.size(); ++i) {
    const std::string key = "tf_frames[" + std::to_string(i) + "]";
    if (!tf[i].is_number_integer() || tf[i].get<int>() < 0 || tf[i].get<int>() >= s.numFrames())
      fail(path, key, "expected a tagged frame index in 0.." + std::to_string(s.numFrames() - 1));
    s.tfFrames.push_back(tf[i].get<int>());
    if (i == 0 && s.tfFrames[0] != 0) fail(path, key, "TF 1 is the tagging, frame 0");
    if (i > 0 && s.tfFrames[i] <= s.tfFrames[i - 1]) fail(path, key, "tagged frames of the TFs must increase");
  }
  if (j.contains("sequence")) {
    const json& q = j["sequence"];
    if (q.contains("flip_angles_deg")) s.flipAngles = q["flip_angles_deg"].get<std::vector<double>>();
    if (q.contains("t1_s")) s.t1 = number(q["t1_s"], path, "sequence.t1_s");
    if (q.contains("noise_sigma")) s.noiseSigma = number(q["noise_sigma"], path, "sequence.noise_sigma");
  }
  const json& slices = member(j, "slices", path, "");
  if (!slices.is_array() || slices.empty()) fail(path, "slices", "expected a non-empty list");
  for (std::size_t i = 0; i < slices.size(); ++i) {
    const std::string where = "slices[" + std::to_string(i) + "]";
    TaggedSlice sl;
    sl.name = member(slices[i], "name", path, where).get<std::string>();
    sl.orientation = member(slices[i], "orientation", path, where).get<std::string>();
    if (sl.orientation != "sagittal" && sl.orientation != "coronal" && sl.orientation != "axial")
      fail(path, where + ".orientation", "expected sagittal, coronal or axial, not '" + sl.orientation + "'");
    const json& tags = member(slices[i], "tags", path, where);
    if (!tags.is_array() || tags.size() != 2) fail(path, where + ".tags", "expected two tag directions");
    for (std::size_t t = 0; t < tags.size(); ++t) {
      const std::string tw = where + ".tags[" + std::to_string(t) + "]";
      TaggedDirection d;
      const json& dir3 = member(tags[t], "direction", path, tw);
      if (!dir3.is_array() || dir3.size() != 3) fail(path, tw + ".direction", "expected 3 numbers");
      for (int a = 0; a < 3; ++a) d.direction[a] = number(dir3[a], path, tw + ".direction");
      if (std::abs(d.direction.norm() - 1) > 1e-6) fail(path, tw + ".direction", "expected a unit vector");
      d.spacing = number(member(tags[t], "spacing_mm", path, tw), path, tw + ".spacing_mm");
      if (!(d.spacing > 0)) fail(path, tw + ".spacing_mm", "expected a positive tag period in mm");
      const json& f = member(tags[t], "file", path, tw);
      if (!f.is_string()) fail(path, tw + ".file", "expected a file name relative to the dataset");
      d.file = (fs::path(dir) / f.get<std::string>()).string();
      if (!fs::is_regular_file(d.file)) fail(path, tw + ".file", "file '" + d.file + "' does not exist");
      sl.tags.push_back(d);
    }
    s.slices.push_back(sl);
  }
  return s;
}

void validateTaggedSeries(const TaggedSeries& s) {
  for (const TaggedSlice& sl : s.slices) {
    Image first;
    for (std::size_t t = 0; t < sl.tags.size(); ++t) {
      const std::string& f = sl.tags[t].file;
      const Image im = readNifti(f);
      validateImage(im, f);
      if (im.dims[2] != 1) throw InputError(f + ": slice '" + sl.name + "': expected a 2D slice (nz = 1), got nz = " + std::to_string(im.dims[2]));
      if (im.ncomp != s.numFrames())
        throw InputError(f + ": slice '" + sl.name + "': " + std::to_string(im.ncomp) + " frames (components), the series has " +
                         std::to_string(s.numFrames()));
      const Eigen::Vector3d normal = im.affine.block<3, 1>(0, 2).normalized();
      if (std::abs(normal.dot(sl.tags[t].direction)) > 1e-3)
        throw InputError(f + ": slice '" + sl.name + "': tag direction " + std::to_string(t) + " is not in the slice plane");
      if (t == 0) {
        first = im;
      } else if (im.dims != first.dims || (im.affine - first.affine).cwiseAbs().maxCoeff() > 1e-6) {
        throw InputError(f + ": slice '" + sl.name + "': the two tag directions are on different pixel grids");
      }
    }
  }
}

Image taggedFrame(const Image& file, int frame) {
  if (frame < 0 || frame >= file.ncomp) throw InputError("tagged slice: frame " + std::to_string(frame) + " out of range");
  Image out = file;
  out.ncomp = 1;
  out.intentCode = 0;
  const std::size_t n = file.numVoxels();
  out.data.assign(file.data.begin() + std::ptrdiff_t(n * frame), file.data.begin() + std::ptrdiff_t(n * (frame + 1)));
  return out;
}

void writeTaggedSeries(const TaggedSeries& s, const std::string& path, const std::string& datasetDir) {
  json j;
  j["format"] = kFormat;
  j["version"] = 1;
  j["unit"] = "mm";
  j["times_s"] = s.times;
  j["tf_frames"] = s.tfFrames;
  j["sequence"] = {{"type", "SPAMM"}, {"flip_angles_deg", s.flipAngles}, {"t1_s", s.t1}};
  if (s.noiseSigma >= 0) j["sequence"]["noise_sigma"] = s.noiseSigma;
  j["slices"] = json::array();
  for (const TaggedSlice& sl : s.slices) {
    json js = {{"name", sl.name}, {"orientation", sl.orientation}, {"tags", json::array()}};
    for (const TaggedDirection& d : sl.tags) {
      const fs::path p(d.file);
      const std::string rel = p.is_absolute() ? fs::relative(p, fs::absolute(datasetDir)).generic_string() : p.generic_string();
      js["tags"].push_back({{"direction", {d.direction[0], d.direction[1], d.direction[2]}}, {"spacing_mm", d.spacing}, {"file", rel}});
    }
    j["slices"].push_back(js);
  }
  writeFileAtomic(path, j.dump(2) + "\n");
}

}  // namespace orosim::core
