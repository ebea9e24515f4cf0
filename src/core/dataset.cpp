#include "src/core/dataset.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "src/core/atomic_file.h"
#include "src/core/dataset_jaw.h"
#include "src/core/dataset_tagged.h"
#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/json_text.h"
#include "src/core/nifti.h"
#include "src/core/surface_ops.h"
#include "src/core/text_input.h"

namespace orosim::core {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "orosim-speaker-dataset";

[[noreturn]] void fail(const std::string& manifest, const std::string& key, const std::string& what) {
  throw InputError(manifest + ": '" + key + "': " + what);
}

const json& member(const json& j, const std::string& key, const std::string& manifest, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) fail(manifest, where.empty() ? key : where + "." + key, "missing");
  return j.at(key);
}

std::string fileIn(const std::string& dir, const json& v, const std::string& manifest, const std::string& key) {
  if (!v.is_string() || v.get<std::string>().empty()) fail(manifest, key, "expected a file name relative to the dataset");
  const fs::path p = fs::path(dir) / v.get<std::string>();
  if (!fs::is_regular_file(p)) fail(manifest, key, "file '" + p.string() + "' does not exist");
  return p.string();
}

std::vector<std::string> fileList(const std::string& dir, const json& v, const std::string& manifest, const std::string& key) {
  if (!v.is_array()) fail(manifest, key, "expected a list of file names");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v.size(); ++i) out.push_back(fileIn(dir, v[i], manifest, key + "[" + std::to_string(i) + "]"));
  return out;
}

std::string relativeTo(const std::string& dir, const std::string& path) {
  const fs::path p(path);
  return p.is_absolute() ? fs::relative(p, fs::absolute(dir)).generic_string() : p.generic_string();
}

bool sameGrid(const Image& a, const Image& b) {
  return a.dims == b.dims && (a.affine - b.affine).cwiseAbs().maxCoeff() < 1e-6 * (1 + a.affine.cwiseAbs().maxCoeff());
}

}  // namespace

const std::vector<std::string>& requiredSurfaces() {
  static const std::vector<std::string> names = {"tongue", "mandible", "hyoid", "palate", "airway"};
  return names;
}

SpeakerDataset readDataset(const std::string& dir) {
  SpeakerDataset d;
  d.dir = dir;
  d.manifest = (fs::path(dir) / "manifest.json").string();
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a directory (expected a speaker dataset)");
  if (!fs::is_regular_file(d.manifest)) throw InputError(d.manifest + ": missing (a speaker dataset has a manifest.json)");
  json j = parseJsonText<json>(readFileBytes(d.manifest), d.manifest);
  const std::string& m = d.manifest;
  if (member(j, "format", m, "") != kFormat) fail(m, "format", std::string("expected \"") + kFormat + "\"");
  if (!member(j, "version", m, "").is_number_integer() || j["version"].get<int>() != 1) fail(m, "version", "expected 1");
  if (!member(j, "unit", m, "").is_string() || j["unit"] != "mm")
    fail(m, "unit", "expected \"mm\" (MRI-facing files are in millimetres)");
  d.name = j.value("name", fs::path(dir).filename().string());
  d.utterance = j.value("utterance", "");
  const json& frames = member(j, "frames", m, "");
  const json& times = member(frames, "times_s", m, "frames");
  if (!times.is_array() || times.empty()) fail(m, "frames.times_s", "expected a non-empty list of times in seconds");
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!times[i].is_number()) fail(m, "frames.times_s[" + std::to_string(i) + "]", "expected a number");
    d.times.push_back(times[i].get<double>());
    if (i > 0 && !(d.times[i] > d.times[i - 1]))
      fail(m, "frames.times_s[" + std::to_string(i) + "]", "times must increase (TF " + std::to_string(i + 1) + ")");
  }
  if (frames.contains("count") && frames["count"] != static_cast<int>(d.times.size()))
    fail(m, "frames.count", "says " + frames["count"].dump() + " but times_s lists " + std::to_string(d.times.size()) + " TFs");
  if (j.contains("key_frames")) {
    for (const auto& [ph, tf] : j["key_frames"].items()) {
      if (!tf.is_number_integer() || tf.get<int>() < 1 || tf.get<int>() > d.numFrames())
        fail(m, "key_frames." + ph, "expected a TF number in 1.." + std::to_string(d.numFrames()));
      d.keyFrames[ph] = tf.get<int>();
    }
  }
  const json& surf = member(j, "surfaces", m, "");
  for (const std::string& c : requiredSurfaces()) d.surfaces[c] = fileIn(dir, member(surf, c, m, "surfaces"), m, "surfaces." + c);
  for (const auto& [c, v] : surf.items())
    if (!d.surfaces.count(c)) d.surfaces[c] = fileIn(dir, v, m, "surfaces." + c);
  for (const auto& c : j.value("partial_surfaces", std::vector<std::string>{})) {
    if (!d.surfaces.count(c)) fail(m, "partial_surfaces", "'" + c + "' is not a surface of the dataset");
    d.partialSurfaces.push_back(c);
  }
  const json& motion = member(j, "motion", m, "");
  d.motionFields = fileList(dir, member(motion, "fields", m, "motion"), m, "motion.fields");
  if (static_cast<int>(d.motionFields.size()) != d.numFrames())
    fail(m, "motion.fields", "lists " + std::to_string(d.motionFields.size()) + " fields but the dataset has " +
                                 std::to_string(d.numFrames()) + " TFs (one T(1->n) per TF, TF 1 included)");
  if (motion.contains("mask")) d.motionMask = fileIn(dir, motion["mask"], m, "motion.mask");
  if (motion.contains("noise_mm")) d.motionNoise = motion["noise_mm"].get<double>();
  if (j.contains("cine")) {
    // The acquired (sparse) volumes, the isotropic super-resolution ones, or both.
    if (j["cine"].contains("volumes") || !j["cine"].contains("isotropic")) {
      d.cineVolumes = fileList(dir, member(j["cine"], "volumes", m, "cine"), m, "cine.volumes");
      if (static_cast<int>(d.cineVolumes.size()) != d.numFrames())
        fail(m, "cine.volumes", "lists " + std::to_string(d.cineVolumes.size()) + " volumes but the dataset has " +
                                    std::to_string(d.numFrames()) + " TFs");
    }
    if (j["cine"].contains("isotropic")) {
      d.cineIsotropic = fileList(dir, j["cine"]["isotropic"], m, "cine.isotropic");
      if (static_cast<int>(d.cineIsotropic.size()) != d.numFrames())
        fail(m, "cine.isotropic", "lists " + std::to_string(d.cineIsotropic.size()) + " volumes but the dataset has " +
                                      std::to_string(d.numFrames()) + " TFs");
    }
  }
  if (j.contains("tagged")) d.tagged = fileIn(dir, j["tagged"], m, "tagged");
  if (j.contains("jaw_points")) d.jawPoints = fileIn(dir, j["jaw_points"], m, "jaw_points");
  if (j.contains("airway")) {
    // The per-TF surfaces, their area functions, or both (a compact dataset keeps only the
    // area functions).
    if (!j["airway"].contains("surfaces") && !j["airway"].contains("area_function"))
      fail(m, "airway", "expected 'surfaces' (one per TF) and/or 'area_function'");
    if (j["airway"].contains("surfaces"))
      d.airwaySurfaces = fileList(dir, member(j["airway"], "surfaces", m, "airway"), m, "airway.surfaces");
    if (!d.airwaySurfaces.empty() && static_cast<int>(d.airwaySurfaces.size()) != d.numFrames())
      fail(m, "airway.surfaces", "lists " + std::to_string(d.airwaySurfaces.size()) + " surfaces but the dataset has " +
                                     std::to_string(d.numFrames()) + " TFs");
    if (j["airway"].contains("area_function")) d.airwayAreaFunction = fileIn(dir, j["airway"]["area_function"], m, "airway.area_function");
  }
  return d;
}

void validateDatasetData(const SpeakerDataset& d) {
  for (const auto& [c, path] : d.surfaces) {
    const TriMesh s = readSurface(path);
    if (s.vertices.size() < 4) throw InputError(path + ": surface '" + c + "' has " + std::to_string(s.vertices.size()) + " points");
    const double size = boundingBox(s.vertices).diagonal().norm();
    // Oral anatomy spans roughly 10-300 mm; metres or micrometres fall far outside.
    if (!(size > 5 && size < 500))
      throw InputError(path + ": surface '" + c + "' spans " + std::to_string(size) +
                       " units; expected millimetres (5-500 mm): is the file in metres or micrometres?");
  }
  Image first;
  for (std::size_t n = 0; n < d.motionFields.size(); ++n) {
    const std::string& path = d.motionFields[n];
    const Image u = readNifti(path);
    validateImage(u, path);
    if (u.ncomp != 3) throw InputError(path + ": TF " + std::to_string(n + 1) + ": " + std::to_string(u.ncomp) + " components per voxel, expected 3 (a displacement field)");
    if (n == 0) {
      first = u;
    } else if (!sameGrid(u, first)) {
      throw InputError(path + ": TF " + std::to_string(n + 1) + ": grid differs from TF 1's (" + std::to_string(u.dims[0]) + "x" +
                       std::to_string(u.dims[1]) + "x" + std::to_string(u.dims[2]) + " vs " + std::to_string(first.dims[0]) + "x" +
                       std::to_string(first.dims[1]) + "x" + std::to_string(first.dims[2]) + ", or another affine)");
    }
  }
  if (!d.motionMask.empty()) {
    const Image mask = readNifti(d.motionMask);
    validateImage(mask, d.motionMask);
    if (mask.ncomp != 1 || !sameGrid(mask, first)) throw InputError(d.motionMask + ": the mask must be a scalar image on the motion fields' grid");
  }
  for (std::size_t n = 0; n < d.cineVolumes.size(); ++n) {
    const Image v = readNifti(d.cineVolumes[n]);
    validateImage(v, d.cineVolumes[n]);
    if (v.ncomp != 1) throw InputError(d.cineVolumes[n] + ": a cine volume must be a scalar image");
  }
  for (const std::string& path : d.cineIsotropic) {
    const Image v = readNifti(path);
    validateImage(v, path);
    if (v.ncomp != 1) throw InputError(path + ": a cine volume must be a scalar image");
  }
  if (!d.tagged.empty()) validateTaggedSeries(readTaggedSeries(d.tagged, d.dir, d.numFrames()));
  if (!d.jawPoints.empty()) readJawPoints(d.jawPoints, d.numFrames());
  for (std::size_t n = 0; n < d.airwaySurfaces.size(); ++n) {
    const std::string& path = d.airwaySurfaces[n];
    const TriMesh s = readSurface(path);
    const double size = s.vertices.size() < 4 ? 0.0 : boundingBox(s.vertices).diagonal().norm();
    if (!(size > 5 && size < 500))
      throw InputError(path + ": airway surface of TF " + std::to_string(n + 1) + " spans " + std::to_string(size) +
                       " units with " + std::to_string(s.vertices.size()) + " points; expected a surface in millimetres (5-500 mm)");
  }
}

void writeDatasetManifest(const SpeakerDataset& d, const std::string& dir) {
  json j;
  j["format"] = kFormat;
  j["version"] = 1;
  j["unit"] = "mm";
  j["name"] = d.name;
  j["utterance"] = d.utterance;
  j["frames"] = {{"count", d.numFrames()}, {"times_s", d.times}};
  j["key_frames"] = d.keyFrames;
  for (const auto& [c, p] : d.surfaces) j["surfaces"][c] = relativeTo(dir, p);
  j["partial_surfaces"] = d.partialSurfaces;
  std::vector<std::string> fields, cine;
  for (const auto& p : d.motionFields) fields.push_back(relativeTo(dir, p));
  for (const auto& p : d.cineVolumes) cine.push_back(relativeTo(dir, p));
  j["motion"]["fields"] = fields;
  if (!d.motionMask.empty()) j["motion"]["mask"] = relativeTo(dir, d.motionMask);
  if (d.motionNoise >= 0) j["motion"]["noise_mm"] = d.motionNoise;
  if (!cine.empty()) j["cine"]["volumes"] = cine;
  std::vector<std::string> iso;
  for (const auto& p : d.cineIsotropic) iso.push_back(relativeTo(dir, p));
  if (!iso.empty()) j["cine"]["isotropic"] = iso;
  if (!d.tagged.empty()) j["tagged"] = relativeTo(dir, d.tagged);
  if (!d.jawPoints.empty()) j["jaw_points"] = relativeTo(dir, d.jawPoints);
  std::vector<std::string> air;
  for (const auto& p : d.airwaySurfaces) air.push_back(relativeTo(dir, p));
  if (!air.empty()) j["airway"]["surfaces"] = air;
  if (!d.airwayAreaFunction.empty()) j["airway"]["area_function"] = relativeTo(dir, d.airwayAreaFunction);
  writeFileAtomic((fs::path(dir) / "manifest.json").string(), j.dump(2) + "\n");
}

}  // namespace orosim::core
