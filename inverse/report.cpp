#include "inverse/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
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

std::string xmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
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

std::string activationPlotSvg(const std::vector<double>& times, const std::vector<std::vector<double>>& acts,
                              const std::vector<std::string>& exciters, const std::vector<KeyFrame>& keys,
                              const std::string& title) {
  if (times.size() != acts.size())
    throw InputError("activation plot: " + std::to_string(times.size()) + " times for " + std::to_string(acts.size()) +
                     " activation rows");
  for (std::size_t i = 0; i < acts.size(); ++i)
    if (acts[i].size() != exciters.size())
      throw InputError("activation plot: row " + std::to_string(i) + " has " + std::to_string(acts[i].size()) +
                       " activations for " + std::to_string(exciters.size()) + " exciters");
  const auto panels = activationPanels(exciters);
  const double W = 760, panelH = 170, top = 40, left = 60, plotW = 520, plotH = 120, legendX = left + plotW + 20;
  const double H = top + panels.size() * panelH + 20;
  const double t0 = times.empty() ? 0 : times.front(), t1 = times.empty() ? 1 : std::max(times.back(), t0 + 1e-12);
  auto X = [&](double t) { return left + plotW * (t - t0) / (t1 - t0); };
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
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " "
    << H << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << W / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" << xmlEscape(title) << "</text>\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const double y0 = top + p * panelH;
    auto Y = [&](double a) { return y0 + plotH * (1 - a); };
    s << "<g class=\"panel\">\n<text x=\"" << left << "\" y=\"" << y0 - 6 << "\" font-weight=\"bold\">"
      << xmlEscape(panels[p].first) << "</text>\n";
    s << "<rect x=\"" << left << "\" y=\"" << y0 << "\" width=\"" << plotW << "\" height=\"" << plotH
      << "\" fill=\"none\" stroke=\"black\"/>\n";
    for (double a : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      s << "<line x1=\"" << left - 4 << "\" y1=\"" << num(Y(a)) << "\" x2=\"" << left << "\" y2=\"" << num(Y(a))
        << "\" stroke=\"black\"/><text x=\"" << left - 7 << "\" y=\"" << num(Y(a) + 4) << "\" text-anchor=\"end\">" << a
        << "</text>\n";
    }
    for (int k = 0; k <= 5; ++k) {
      const double t = t0 + (t1 - t0) * k / 5.0;
      char lab[32];
      std::snprintf(lab, sizeof lab, "%.3g", t);
      s << "<line x1=\"" << num(X(t)) << "\" y1=\"" << y0 + plotH << "\" x2=\"" << num(X(t)) << "\" y2=\"" << y0 + plotH + 4
        << "\" stroke=\"black\"/><text x=\"" << num(X(t)) << "\" y=\"" << y0 + plotH + 15 << "\" text-anchor=\"middle\">" << lab
        << "</text>\n";
    }
    s << "<text x=\"" << left + plotW / 2 << "\" y=\"" << y0 + plotH + 28 << "\" text-anchor=\"middle\">time (s)</text>\n";
    s << "<text x=\"" << 16 << "\" y=\"" << y0 + plotH / 2 << "\" transform=\"rotate(-90 16 " << y0 + plotH / 2
      << ")\" text-anchor=\"middle\">activation</text>\n";
    for (const KeyFrame& k : keys) {
      if (k.time < t0 || k.time > t1) continue;
      s << "<line x1=\"" << num(X(k.time)) << "\" y1=\"" << y0 << "\" x2=\"" << num(X(k.time)) << "\" y2=\"" << y0 + plotH
        << "\" stroke=\"#555\" stroke-dasharray=\"3,3\"/><text x=\"" << num(X(k.time) + 2) << "\" y=\"" << y0 + 10
        << "\" fill=\"#555\">" << xmlEscape(k.label) << "</text>\n";
    }
    int colourIndex = 0;
    for (std::size_t j = 0; j < panels[p].second.size(); ++j) {
      const int e = panels[p].second[j];
      const std::string base = baseName(exciters[e]);
      const char* seg = segmentColour(base);
      const bool right = base != exciters[e] && exciters[e].back() == 'R';
      const char* colour = seg ? seg : palette[colourIndex++ % 10];
      s << "<polyline class=\"exciter\" data-exciter=\"" << xmlEscape(exciters[e]) << "\" fill=\"none\" stroke=\"" << colour
        << "\" stroke-width=\"1.5\"" << (right ? " stroke-dasharray=\"5,2\"" : "") << " points=\"";
      for (std::size_t i = 0; i < times.size(); ++i)
        s << (i ? " " : "") << num(X(times[i])) << "," << num(Y(std::clamp(acts[i][e], 0.0, 1.0)));
      s << "\"/>\n";
      const double ly = y0 + 10 + 14 * j;
      s << "<line x1=\"" << legendX << "\" y1=\"" << ly - 4 << "\" x2=\"" << legendX + 18 << "\" y2=\"" << ly - 4
        << "\" stroke=\"" << colour << "\" stroke-width=\"2\"" << (right ? " stroke-dasharray=\"5,2\"" : "")
        << "/><text x=\"" << legendX + 23 << "\" y=\"" << ly << "\">" << xmlEscape(exciters[e]) << "</text>\n";
    }
    s << "</g>\n";
  }
  s << "</svg>\n";
  return s.str();
}

void writeActivationPlot(const std::string& path, const std::vector<double>& times, const std::vector<std::vector<double>>& acts,
                         const std::vector<std::string>& exciters, const std::vector<KeyFrame>& keys, const std::string& title) {
  core::writeFileAtomic(path, activationPlotSvg(times, acts, exciters, keys, title));
}

}  // namespace orosim::inverse
