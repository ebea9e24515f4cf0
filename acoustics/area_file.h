// Area-function files (docs/acoustics.md): a static table (one row per section) or a time-
// varying one (time_s, area_1_mm2 .. area_N_mm2), lips-first or glottis-first, read into
// glottis-first SI frames with every bad cell named by file and line.
#pragma once
#include <string>
#include <vector>

#include "acoustics/tube.h"

namespace orosim::acoustics {

struct AreaInput {
  std::vector<double> times;            // one per frame (static: {0})
  std::vector<AreaFunction> frames;  // glottis first, m^2 and m
  bool timeVarying = false;
};

// Reads `path`; sections below `floorMm2` (closed or nearly) are raised to it, so the tube
// stays defined. Throws InputError naming the file, the line and the column.
AreaInput readAreaFile(const std::string& path, double floorMm2 = 1.0);

// The frame at time t (piecewise linear between frames; a static input at any t).
AreaFunction frameAt(const AreaInput& in, double t);

}  // namespace orosim::acoustics
