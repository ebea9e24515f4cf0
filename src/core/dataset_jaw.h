// Lower-lip and chin points of a speaker dataset (docs/dataset.md, "jaw_points"): the
// tracked positions (mm) of about 20 points that move with the mandible, one row per TF,
// from which the jaw's rigid motion is fitted. CSV: "# unit: mm", columns time_s and
// NAME_x, NAME_y, NAME_z per point.
#pragma once
#include <string>
#include <vector>

#include "src/core/mesh.h"

namespace orosim::core {

struct JawPoints {
  std::vector<std::string> names;
  std::vector<double> times;                 // s, one per TF
  std::vector<std::vector<Vec3>> positions;  // [tf][point], mm
};

// InputError naming the file (and line) for a unit other than mm, columns that are not
// x, y, z triples, fewer than 3 points, or a row count other than `numTfs`.
JawPoints readJawPoints(const std::string& path, int numTfs);
void writeJawPoints(const std::string& path, const JawPoints& p, const std::vector<std::string>& comments = {});

}  // namespace orosim::core
