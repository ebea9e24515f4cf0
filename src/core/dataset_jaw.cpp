#include "src/core/dataset_jaw.h"

#include <cmath>

#include "src/core/csv.h"
#include "src/core/error.h"

namespace orosim::core {

JawPoints readJawPoints(const std::string& path, int numTfs) {
  const CsvTable t = readCsv(path);
  const std::string unit = t.metadata("unit");
  if (!unit.empty() && unit != "mm") throw InputError(path + ": unit '" + unit + "', expected mm");
  if (t.numColumns() < 10 || (t.numColumns() - 1) % 3 != 0 || t.columns[0] != "time_s")
    throw InputError(path + ": expected columns time_s, then NAME_x, NAME_y, NAME_z for at least 3 points");
  JawPoints p;
  for (std::size_t c = 1; c < t.numColumns(); c += 3) {
    const std::string& x = t.columns[c];
    if (x.size() < 3 || x.substr(x.size() - 2) != "_x") throw InputError(path + ": column '" + x + "' should be NAME_x");
    const std::string name = x.substr(0, x.size() - 2);
    if (t.columns[c + 1] != name + "_y" || t.columns[c + 2] != name + "_z")
      throw InputError(path + ": columns after '" + x + "' should be " + name + "_y and " + name + "_z");
    p.names.push_back(name);
  }
  if (static_cast<int>(t.numRows()) != numTfs)
    throw InputError(path + ": " + std::to_string(t.numRows()) + " rows, expected one per TF (" + std::to_string(numTfs) + ")");
  for (std::size_t r = 0; r < t.numRows(); ++r) {
    p.times.push_back(t.rows[r][0]);
    std::vector<Vec3> row;
    for (std::size_t c = 1; c < t.numColumns(); c += 3) {
      const Vec3 v(t.rows[r][c], t.rows[r][c + 1], t.rows[r][c + 2]);
      if (!v.allFinite()) throw InputError(path + ": line " + std::to_string(t.rowLines.empty() ? 0 : t.rowLines[r]) + ": non-finite position");
      row.push_back(v);
    }
    p.positions.push_back(row);
  }
  return p;
}

void writeJawPoints(const std::string& path, const JawPoints& p, const std::vector<std::string>& comments) {
  CsvTable t;
  t.comments = comments;
  t.comments.push_back("unit: mm");
  t.columns = {"time_s"};
  for (const std::string& n : p.names)
    for (const char* c : {"_x", "_y", "_z"}) t.columns.push_back(n + c);
  for (std::size_t r = 0; r < p.positions.size(); ++r) {
    std::vector<double> row{p.times.at(r)};
    for (const Vec3& v : p.positions[r]) row.insert(row.end(), {v[0], v[1], v[2]});
    t.rows.push_back(row);
  }
  writeCsv(path, t);
}

}  // namespace orosim::core
