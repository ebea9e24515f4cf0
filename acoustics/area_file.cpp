#include "acoustics/area_file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "acoustics/time_domain.h"
#include "src/core/csv.h"
#include "src/core/error.h"
#include "src/core/log.h"

namespace orosim::acoustics {

namespace {


// Line numbers of the header and data rows (the CSV reader skips blank and '#' lines).
std::vector<long> rowLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<long> lines;
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    lines.push_back(n);
  }
  return lines;
}

double positiveValue(const std::string& path, long line, const std::string& column, double v) {
  if (!(v > 0) || !std::isfinite(v))
    throw InputError(path, line, "column '" + column + "': " + std::to_string(v) + " (expected a positive value)");
  return v;
}

// An area (mm^2): finite and >= 0; 0 is a closed section (the airway's planes report exactly
// 0 there), raised to `floor` like every area below it, so the tube stays defined.
double areaValue(const std::string& path, long line, const std::string& column, double v, double floor, int& floored) {
  if (!(v >= 0) || !std::isfinite(v))
    throw InputError(path, line, "column '" + column + "': " + std::to_string(v) + " (expected an area >= 0; 0 is a closed section)");
  if (v < floor) {
    ++floored;
    return floor;
  }
  return v;
}

}  // namespace

AreaInput readAreaFile(const std::string& path, double floorMm2) {
  int floored = 0;
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file");
  const core::CsvTable t = core::readCsv(path);
  const std::vector<long> lines = rowLines(path);
  const long header = lines.empty() ? 0 : lines.front();
  auto rowLine = [&](std::size_t r) { return r + 1 < lines.size() ? lines[r + 1] : 0L; };
  const std::string order = t.metadata("order");
  if (order != "lips-first" && order != "glottis-first")
    throw InputError(path, 0, "expected a comment '# order: lips-first' or '# order: glottis-first' (got '" + order + "')");
  const bool lipsFirst = order == "lips-first";
  if (t.numRows() == 0) throw InputError(path, header, "no data rows");
  double fixedLength = 0;  // mm, from the header
  const std::string fl = t.metadata("section_length_mm");
  if (!fl.empty()) {
    try {
      std::size_t used;
      fixedLength = std::stod(fl, &used);
      if (used != fl.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError(path, 0, "'# section_length_mm: " + fl + "': expected a number");
    }
    positiveValue(path, 0, "section_length_mm", fixedLength);
  }
  AreaInput in;
  in.timeVarying = t.findColumn("time_s") >= 0;
  if (in.timeVarying) {
    // time_s, area_1_mm2 .. area_N_mm2 (section 1 first in the stated order), optional section_length_mm.
    int lengthCol = -1;
    std::vector<int> areaCols;
    for (std::size_t c = 0; c < t.numColumns(); ++c) {
      const std::string& name = t.columns[c];
      if (name == "time_s") continue;
      if (name == "section_length_mm") {
        lengthCol = static_cast<int>(c);
        continue;
      }
      if (name != "area_" + std::to_string(areaCols.size() + 1) + "_mm2")
        throw InputError(path, header, "column '" + name + "': expected time_s, area_" + std::to_string(areaCols.size() + 1) +
                                           "_mm2 (areas numbered from 1 in order) or section_length_mm");
      areaCols.push_back(static_cast<int>(c));
    }
    if (areaCols.empty()) throw InputError(path, header, "no area columns (expected area_1_mm2, area_2_mm2, ...)");
    if (lengthCol < 0 && fixedLength <= 0)
      throw InputError(path, header, "no section length: expected a column section_length_mm or a comment '# section_length_mm: L'");
    const int tc = t.column("time_s");
    for (std::size_t r = 0; r < t.numRows(); ++r) {
      const long line = rowLine(r);
      const double time = t.rows[r][tc];
      if (!std::isfinite(time) || time < 0 || (r > 0 && !(time > in.times.back())))
        throw InputError(path, line, "time_s " + std::to_string(time) + " (expected times >= 0 increasing from row to row)");
      const double len = lengthCol >= 0 ? positiveValue(path, line, "section_length_mm", t.rows[r][lengthCol]) : fixedLength;
      AreaFunction a;
      for (int c : areaCols) {
        a.area.push_back(areaValue(path, line, t.columns[c], t.rows[r][c], floorMm2, floored) * 1e-6);
        a.length.push_back(len * 1e-3);
      }
      if (lipsFirst) std::reverse(a.area.begin(), a.area.end());
      in.times.push_back(time);
      in.frames.push_back(a);
    }
  } else {
    // One row per section: [section], [position_mm], area_mm2, [length_mm].
    for (const std::string& name : t.columns)
      if (name != "section" && name != "position_mm" && name != "area_mm2" && name != "length_mm")
        throw InputError(path, header, "column '" + name + "': expected section, position_mm, area_mm2, length_mm (a time-varying "
                                                          "file has time_s first)");
    const int ac_ = t.column("area_mm2", path);
    const int lc = t.findColumn("length_mm");
    if (lc < 0 && fixedLength <= 0)
      throw InputError(path, header, "no section length: expected a column length_mm or a comment '# section_length_mm: L'");
    AreaFunction a;
    for (std::size_t r = 0; r < t.numRows(); ++r) {
      const long line = rowLine(r);
      a.area.push_back(areaValue(path, line, "area_mm2", t.rows[r][ac_], floorMm2, floored) * 1e-6);
      a.length.push_back((lc >= 0 ? positiveValue(path, line, "length_mm", t.rows[r][lc]) : fixedLength) * 1e-3);
    }
    if (lipsFirst) {
      std::reverse(a.area.begin(), a.area.end());
      std::reverse(a.length.begin(), a.length.end());
    }
    in.times = {0.0};
    in.frames = {a};
  }
  if (floored > 0)
    core::logInfo() << path << ": " << floored << " section area(s) below " << floorMm2 << " mm^2 (closed or nearly) raised to it";
  return in;
}

AreaFunction frameAt(const AreaInput& in, double t) {
  if (in.frames.size() == 1) return in.frames.front();
  return TractShape(in.times, in.frames).at(t);
}


}  // namespace orosim::acoustics
