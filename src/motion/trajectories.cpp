#include "src/motion/trajectories.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "src/core/error.h"
#include "src/core/model_file.h"

namespace orosim::motion {

namespace {

// u_{1->n}(p) by the options' sampling; the point must be inside the field's grid.
Vec3 displacementAt(const DisplacementField& u, const ControlPoint& p, const TrajectoryOptions& o) {
  if (!u.contains(p.position)) {
    std::ostringstream s;
    s << u.name() << ": control point '" << p.name << "' at (" << p.position.x() << " " << p.position.y() << " "
      << p.position.z() << ") mm is outside the field's grid; expected every control point inside";
    throw InputError(s.str());
  }
  if (o.averagingRadiusMm > 0 || o.roi) return sphereAverage(u, p.position, o.averagingRadiusMm, nullptr, o.roi);
  return u(p.position);
}

void checkTimes(const std::vector<double>& times, std::size_t fields) {
  if (times.size() != fields + 1)
    throw InputError("trajectories: " + std::to_string(times.size()) + " TF times for " + std::to_string(fields) +
                     " fields T(1->n); expected one time per TF (TF1 included)");
  for (std::size_t i = 1; i < times.size(); ++i)
    if (!(times[i] > times[i - 1]))
      throw InputError("trajectories: TF times must increase (TF" + std::to_string(i + 1) + " at " +
                       std::to_string(times[i]) + " s)");
}

void finish(Trajectories& t, const TrajectoryOptions& o) {
  if (!o.keyFrames.empty()) applyKeyFrames(t, o.keyFrames, o.interpolation);
}

}  // namespace

Trajectories tissueTrajectories(const std::vector<ControlPoint>& points, const std::vector<DisplacementField>& fromTf1,
                                const std::vector<double>& tfTimes, const TrajectoryOptions& o) {
  checkTimes(tfTimes, fromTf1.size());
  Trajectories t;
  t.times = tfTimes;
  for (const ControlPoint& p : points) t.names.push_back(p.name);
  std::vector<Vec3> row;
  for (const ControlPoint& p : points) row.push_back(p.position);
  t.positions.push_back(row);
  for (const DisplacementField& u : fromTf1) {
    for (std::size_t i = 0; i < points.size(); ++i) row[i] = points[i].position + displacementAt(u, points[i], o);
    t.positions.push_back(row);
  }
  finish(t, o);
  return t;
}

std::vector<RigidFit> jawPoses(const std::vector<ControlPoint>& jawPoints, const std::vector<DisplacementField>& fromTf1,
                               const TrajectoryOptions& o) {
  std::vector<Vec3> rest;
  for (const ControlPoint& p : jawPoints) rest.push_back(p.position);
  std::vector<RigidFit> poses{fitRigid(rest, rest, "jaw points at TF1")};
  poses[0].transform = RigidTransform{};
  poses[0].rmsResidual = poses[0].maxResidual = 0;
  for (std::size_t n = 0; n < fromTf1.size(); ++n) {
    std::vector<Vec3> moved;
    for (const ControlPoint& p : jawPoints) moved.push_back(p.position + displacementAt(fromTf1[n], p, o));
    poses.push_back(fitRigid(rest, moved, "jaw points at TF" + std::to_string(n + 2)));
  }
  return poses;
}

Trajectories markerTrajectories(const std::vector<ControlPoint>& markers, const std::vector<RigidFit>& poses,
                                const std::vector<double>& tfTimes, const TrajectoryOptions& o) {
  if (poses.empty()) throw InputError("marker trajectories: no jaw poses");
  checkTimes(tfTimes, poses.size() - 1);
  Trajectories t;
  t.times = tfTimes;
  for (const ControlPoint& m : markers) t.names.push_back("marker:" + m.name);
  for (const RigidFit& f : poses) {
    std::vector<Vec3> row;
    for (const ControlPoint& m : markers) row.push_back(f.transform(m.position));
    t.positions.push_back(row);
  }
  finish(t, o);
  return t;
}

Trajectories motionTargets(const std::vector<ControlPoint>& tissuePoints, const std::vector<ControlPoint>& jawPoints,
                           const std::vector<ControlPoint>& markers, const std::vector<DisplacementField>& fromTf1,
                           const std::vector<double>& tfTimes, const TrajectoryOptions& options) {
  Trajectories t = tissueTrajectories(tissuePoints, fromTf1, tfTimes, options);
  if (jawPoints.empty()) {
    if (!markers.empty()) throw InputError("motion targets: markers given but no jaw points to fit the jaw's motion to");
    return t;
  }
  return combineTrajectories(t, markerTrajectories(markers, jawPoses(jawPoints, fromTf1, options), tfTimes, options));
}

Trajectories combineTrajectories(const Trajectories& a, const Trajectories& b) {
  if (a.times != b.times) throw InputError("trajectories: cannot combine targets sampled at different times");
  Trajectories c = a;
  std::set<std::string> seen(a.names.begin(), a.names.end());
  for (const std::string& n : b.names)
    if (!seen.insert(n).second) throw InputError("trajectories: target '" + n + "' appears twice");
  c.names.insert(c.names.end(), b.names.begin(), b.names.end());
  for (std::size_t f = 0; f < c.positions.size(); ++f)
    c.positions[f].insert(c.positions[f].end(), b.positions[f].begin(), b.positions[f].end());
  return c;
}

void applyKeyFrames(Trajectories& t, const std::vector<int>& keys, TemporalInterpolation kind) {
  const int nf = int(t.times.size());
  std::vector<int> k = keys;
  std::sort(k.begin(), k.end());
  k.erase(std::unique(k.begin(), k.end()), k.end());
  if (k.empty() || k.front() != 0 || k.back() != nf - 1)
    throw InputError("trajectories: key TFs must include the first (index 0) and the last (index " +
                     std::to_string(nf - 1) + ") TF, so that every TF lies between two keys");
  std::vector<double> keyTimes;
  for (int f : k) keyTimes.push_back(t.times[f]);
  for (std::size_t target = 0; target < t.names.size(); ++target) {
    std::vector<Vec3> keyPos;
    for (int f : k) keyPos.push_back(t.positions[f][target]);
    const std::vector<Vec3> all = interpolateTrajectory(keyTimes, keyPos, t.times, kind);
    for (int f = 0; f < nf; ++f) t.positions[f][target] = all[f];
  }
}

core::CsvTable trajectoryTable(const Trajectories& t, const std::vector<std::string>& comments) {
  core::CsvTable table;
  table.comments.push_back("unit: mm");
  table.comments.insert(table.comments.end(), comments.begin(), comments.end());
  table.columns.push_back("time_s");
  for (const std::string& n : t.names)
    for (const char* axis : {"_x", "_y", "_z"}) table.columns.push_back(n + axis);
  for (std::size_t f = 0; f < t.times.size(); ++f) {
    std::vector<double> row{t.times[f]};
    for (const Vec3& p : t.positions[f]) row.insert(row.end(), {p.x(), p.y(), p.z()});
    table.rows.push_back(row);
  }
  return table;
}

void writeTrajectories(const std::string& path, const Trajectories& t, const std::vector<std::string>& comments) {
  core::writeCsv(path, trajectoryTable(t, comments));
}

Trajectories parseTrajectories(const core::CsvTable& table, const std::string& name) {
  const std::string unit = table.metadata("unit");
  const double s = unit.empty() ? 1.0 : core::unitToMetres(unit, name) * 1e3;
  Trajectories t;
  t.times = table.columnValues("time_s", name);
  std::vector<int> cols;
  std::vector<bool> used(table.numColumns(), false);
  used[table.column("time_s", name)] = true;
  for (const std::string& c : table.columns) {
    if (c.size() < 3 || c.compare(c.size() - 2, 2, "_x") != 0) continue;
    const std::string base = c.substr(0, c.size() - 2);
    t.names.push_back(base);
    for (const char* axis : {"_x", "_y", "_z"}) {
      cols.push_back(table.column(base + axis, name));
      used[cols.back()] = true;
    }
  }
  for (std::size_t c = 0; c < used.size(); ++c)
    if (!used[c])
      throw InputError(name + ": column '" + table.columns[c] + "': expected time_s or NAME_x, NAME_y, NAME_z per target");
  for (const auto& row : table.rows) {
    std::vector<Vec3> p;
    for (std::size_t i = 0; i < t.names.size(); ++i)
      p.emplace_back(s * row[cols[3 * i]], s * row[cols[3 * i + 1]], s * row[cols[3 * i + 2]]);
    t.positions.push_back(p);
  }
  return t;
}

Trajectories readTrajectories(const std::string& path) { return parseTrajectories(core::readCsv(path), path); }

}  // namespace orosim::motion
