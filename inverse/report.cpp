#include "inverse/report.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "src/core/atomic_file.h"
#include "src/core/error.h"

namespace orosim::inverse {

namespace {

std::vector<std::string> splitList(const std::string& spec) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : spec + ",") {
    if (ch == ',') {
      const auto b = cur.find_first_not_of(" \t"), e = cur.find_last_not_of(" \t");
      out.push_back(b == std::string::npos ? "" : cur.substr(b, e - b + 1));
      cur.clear();
    } else {
      cur += ch;
    }
  }
  return out;
}

// The base muscle name of an exciter: without a _L / _R side.
std::string baseName(const std::string& n) {
  if (n.size() > 2 && (n.compare(n.size() - 2, 2, "_L") == 0 || n.compare(n.size() - 2, 2, "_R") == 0))
    return n.substr(0, n.size() - 2);
  return n;
}

}  // namespace

std::vector<KeyFrame> parseKeyFrames(const std::string& spec, const std::vector<double>& frameTimes, const std::string& what) {
  std::vector<KeyFrame> out;
  if (spec.empty()) return out;
  for (const std::string& tok : splitList(spec)) {
    std::size_t used = 0;
    long v = 0;
    try {
      v = std::stol(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (tok.empty() || used != tok.size() || v < 1)
      throw InputError(what + ": key frame '" + tok + "' is not a time-frame number (1 = the first row of the targets)");
    if (static_cast<std::size_t>(v) > frameTimes.size())
      throw InputError(what + ": key frame " + tok + " is beyond the targets' " + std::to_string(frameTimes.size()) +
                       " time frames");
    out.push_back({"TF" + tok, frameTimes[v - 1], static_cast<int>(v)});
  }
  return out;
}

std::vector<KeyFrame> parseKeyTimes(const std::string& spec, const std::string& what) {
  std::vector<KeyFrame> out;
  if (spec.empty()) return out;
  for (const std::string& tok : splitList(spec)) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (tok.empty() || used != tok.size() || !std::isfinite(v))
      throw InputError(what + ": key time '" + tok + "' is not a number of seconds");
    out.push_back({"t=" + tok + " s", v, 0});
  }
  return out;
}

ErrorStats errorStats(const std::vector<double>& e) {
  ErrorStats s;
  s.count = static_cast<int>(e.size());
  if (e.empty()) return s;
  double sum = 0;
  for (double v : e) sum += v, s.max = std::max(s.max, v);
  s.mean = sum / e.size();
  if (e.size() > 1) {
    double q = 0;
    for (double v : e) q += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(q / (e.size() - 1));
  }
  return s;
}

std::vector<KeyFrameError> keyFrameErrors(const std::vector<KeyFrame>& keys, const std::vector<double>& times,
                                          const std::vector<std::vector<Vec3>>& pos, const Trajectories& traj,
                                          const std::vector<bool>& isMarker) {
  if (times.size() != pos.size() || times.empty())
    throw InputError("key-frame errors: " + std::to_string(times.size()) + " times for " + std::to_string(pos.size()) +
                     " recorded positions");
  std::vector<KeyFrameError> out;
  const double slack = 1e-9 * std::max(1.0, std::abs(times.back()));
  for (const KeyFrame& k : keys) {
    if (k.time < times.front() - slack || k.time > times.back() + slack) {
      std::ostringstream s;
      s << "key frame " << k.label << " (t = " << k.time << " s) is outside the simulated time " << times.front() << " .. "
        << times.back() << " s";
      throw InputError(s.str());
    }
    std::size_t i = std::upper_bound(times.begin(), times.end(), k.time) - times.begin();
    i = std::clamp<std::size_t>(i, 1, times.size() - 1);
    const double span = times.size() > 1 ? times[i] - times[i - 1] : 1.0;
    const double w = times.size() > 1 ? std::clamp((k.time - times[i - 1]) / span, 0.0, 1.0) : 0.0;
    KeyFrameError r;
    r.key = k;
    std::vector<double> tongue, jaw;
    const std::size_t nt = pos.front().size();
    for (std::size_t t = 0; t < nt; ++t) {
      const Vec3 x = times.size() > 1 ? Vec3((1 - w) * pos[i - 1].at(t) + w * pos[i].at(t)) : pos[0].at(t);
      const double e = (x - traj.position(t, k.time)).norm();
      r.perTarget.push_back(e);
      (t < isMarker.size() && isMarker[t] ? jaw : tongue).push_back(e);
    }
    r.tongue = errorStats(tongue);
    r.jaw = errorStats(jaw);
    r.all = errorStats(r.perTarget);
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<std::pair<std::string, std::vector<int>>> activationPanels(const std::vector<std::string>& exciters) {
  const std::vector<std::pair<std::string, std::set<std::string>>> groups = {
      {"GG (genioglossus A/M/P)", {"GGA", "GGM", "GGP", "GG"}},
      {"VERT (verticalis A/M/P)", {"VERTA", "VERTM", "VERTP", "VERT"}},
      {"TRANS (transversus A/M/P)", {"TRANSA", "TRANSM", "TRANSP", "TRANS"}},
      {"HG, STY, IL, SL", {"HG", "STY", "IL", "SL"}},
      {"floor of the mouth: GH, MH", {"GH", "MH"}},
      {"jaw closers: AT MT PT SM DM MP", {"AT", "MT", "PT", "SM", "DM", "MP", "AM", "PM"}},
      {"jaw openers, hyoid elevators: AD PD SH SP IP", {"AD", "PD", "SH", "SP", "IP"}}};
  std::vector<std::pair<std::string, std::vector<int>>> out;
  std::vector<bool> used(exciters.size(), false);
  for (const auto& [title, names] : groups) {
    std::vector<int> idx;
    for (std::size_t k = 0; k < exciters.size(); ++k)
      if (names.count(baseName(exciters[k]))) idx.push_back(static_cast<int>(k)), used[k] = true;
    if (!idx.empty()) out.emplace_back(title, idx);
  }
  std::vector<int> rest;
  for (std::size_t k = 0; k < exciters.size(); ++k)
    if (!used[k]) rest.push_back(static_cast<int>(k));
  if (!rest.empty()) out.emplace_back("other exciters", rest);
  return out;
}

core::svg::Figure activationFigure(const std::vector<double>& times, const std::vector<std::vector<double>>& acts,
                                   const std::vector<std::string>& exciters, const std::vector<KeyFrame>& keys,
                                   const std::string& title) {
  if (times.size() != acts.size())
    throw InputError("activation plot: " + std::to_string(times.size()) + " times for " + std::to_string(acts.size()) +
                     " activation rows");
  for (std::size_t i = 0; i < acts.size(); ++i)
    if (acts[i].size() != exciters.size())
      throw InputError("activation plot: row " + std::to_string(i) + " has " + std::to_string(acts[i].size()) +
                       " activations for " + std::to_string(exciters.size()) + " exciters");
  const double t0 = times.empty() ? 0 : times.front(), t1 = times.empty() ? 1 : std::max(times.back(), t0 + 1e-12);
  // Segment colours as in the seed's figure: anterior red, middle blue, posterior green.
  auto segmentColour = [](const std::string& base) -> const char* {
    const char c = base.empty() ? ' ' : base.back();
    const bool seg = base.size() > 2 && (base.rfind("GG", 0) == 0 || base.rfind("VERT", 0) == 0 || base.rfind("TRANS", 0) == 0);
    if (!seg) return nullptr;
    if (c == 'A') return "#d62728";
    if (c == 'M') return "#1f77b4";
    if (c == 'P') return "#2ca02c";
    return nullptr;
  };
  const char* palette[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  core::svg::Figure f;
  f.title = title;
  f.plotWidth = 520;
  f.plotHeight = 120;
  f.marginLeft = 60;
  f.marginTop = 22;
  f.marginBottom = 38;
  f.legendWidth = 160;
  f.fontSize = 11;
  for (const auto& [panelTitle, members] : activationPanels(exciters)) {
    core::svg::Panel p;
    p.title = panelTitle;
    p.legend = core::svg::Legend::Right;
    p.x.label = "time (s)";
    p.x.lo = t0;
    p.x.hi = t1;
    p.x.grid = false;
    p.y.label = "activation";
    p.y.lo = 0;
    p.y.hi = 1;
    p.y.ticks = {0, 0.25, 0.5, 0.75, 1};
    p.y.grid = false;
    for (const KeyFrame& k : keys) p.marks.push_back({k.time, k.label});
    int colourIndex = 0;
    for (int e : members) {
      const std::string base = baseName(exciters[e]);
      const char* seg = segmentColour(base);
      core::svg::Series s;
      s.label = exciters[e];
      s.colour = seg ? seg : palette[colourIndex++ % 10];
      if (base != exciters[e] && exciters[e].back() == 'R') s.dash = "5,2";
      s.cssClass = "exciter";
      s.data = {{"exciter", exciters[e]}};
      s.x = times;
      for (const auto& row : acts) s.y.push_back(row[e]);
      p.series.push_back(std::move(s));
    }
    f.panels.push_back(std::move(p));
  }
  return f;
}

std::string activationPlotSvg(const std::vector<double>& times, const std::vector<std::vector<double>>& acts,
                              const std::vector<std::string>& exciters, const std::vector<KeyFrame>& keys,
                              const std::string& title) {
  core::svg::Figure f = activationFigure(times, acts, exciters, keys, title);
  f.xmlDeclaration = true;
  return core::svg::render(f);
}

void writeActivationPlot(const std::string& path, const std::vector<double>& times, const std::vector<std::vector<double>>& acts,
                         const std::vector<std::string>& exciters, const std::vector<KeyFrame>& keys, const std::string& title) {
  core::writeFileAtomic(path, activationPlotSvg(times, acts, exciters, keys, title));
}

}  // namespace orosim::inverse
