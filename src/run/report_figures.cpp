#include "src/run/report_figures.h"

#include <cmath>

#include "src/run/html.h"

namespace orosim::run {

namespace {

using html::member;
namespace svg = core::svg;

const char* palette[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};

std::string str(const Json& j, const std::string& fallback = "") { return j.is_string() ? j.get<std::string>() : fallback; }

std::vector<svg::Mark> keyMarks(const Json& results) {
  std::vector<svg::Mark> m;
  for (const inverse::KeyFrame& k : keyFrames(results)) m.push_back({k.time, k.label});
  return m;
}

svg::Series line(const std::string& label, const std::string& colour, std::vector<double> x, std::vector<double> y,
                 const std::string& dash = "") {
  svg::Series s;
  s.label = label;
  s.colour = colour;
  s.x = std::move(x);
  s.y = std::move(y);
  s.dash = dash;
  return s;
}

// A panel over time from 0 up, the key frames marked.
svg::Panel timePanel(const Json& results, const std::string& ylabel) {
  svg::Panel p;
  p.x.label = "time (s)";
  p.y.label = ylabel;
  p.y.lo = 0;
  p.marks = keyMarks(results);
  return p;
}

// A figure of one panel, or an empty one when the panel has no series.
svg::Figure onePanel(svg::Panel p, double plotHeight) {
  svg::Figure f;
  if (p.series.empty()) return f;
  f.plotHeight = plotHeight;
  f.panels.push_back(std::move(p));
  return f;
}

// Panels two by two (a panel per vowel, component or key frame).
svg::Figure twoColumns(double plotHeight) {
  svg::Figure f;
  f.columns = 2;
  f.plotWidth = 420;
  f.plotHeight = plotHeight;
  f.marginTop = 30;
  return f;
}

std::string frameTitle(const Json& k) {
  std::string t = str(member(k, "label"), "?");
  if (member(k, "frame").is_number_integer()) t += "  (TF" + std::to_string(member(k, "frame").get<long>()) + ")";
  return t;
}

}  // namespace

std::vector<inverse::KeyFrame> keyFrames(const Json& results) {
  std::vector<inverse::KeyFrame> out;
  for (const Json& k : member(member(results, "speaker"), "key_frames")) {
    inverse::KeyFrame f;
    f.label = str(member(k, "label"), "?");
    f.time = member(k, "time_s").is_number() ? member(k, "time_s").get<double>() : NAN;
    f.frame = member(k, "frame").is_number_integer() ? member(k, "frame").get<int>() : 0;
    if (std::isfinite(f.time)) out.push_back(f);
  }
  return out;
}

std::vector<std::string> exciterNames(const Json& results) {
  std::vector<std::string> out;
  for (const Json& e : member(member(results, "activations"), "exciters")) out.push_back(str(e, "?"));
  return out;
}

std::vector<std::vector<double>> activationRows(const Json& results) {
  std::vector<std::vector<double>> rows;
  for (const Json& r : member(member(results, "activations"), "values")) rows.push_back(html::doubles(r));
  return rows;
}

svg::Figure activationsFigure(const Json& results) {
  const Json& a = member(results, "activations");
  const std::vector<double> t = html::doubles(member(a, "time_s"));
  const std::vector<std::string> names = exciterNames(results);
  if (t.empty() || names.empty()) return {};
  return inverse::activationFigure(t, activationRows(results), names, keyFrames(results), "");
}

svg::Figure trackingFigure(const Json& results) {
  const Json& o = member(member(results, "tracking"), "over_time");
  const std::vector<double> t = html::doubles(member(o, "time_s"));
  if (t.empty()) return {};
  svg::Panel p = timePanel(results, "RMS error (mm)");
  for (const auto& [key, label, colour] : {std::tuple<const char*, const char*, const char*>{"tongue_rms_mm", "tongue", "#d62728"},
                                           {"jaw_rms_mm", "jaw markers", "#1f77b4"}}) {
    const std::vector<double> y = html::doubles(member(o, key));
    if (y.size() == t.size()) p.series.push_back(line(label, colour, t, y));
  }
  return onePanel(std::move(p), 240);
}

svg::Figure areaFunctionFigure(const Json& results) {
  svg::Figure f = twoColumns(220);
  for (const Json& v : member(member(results, "area_function"), "vowels")) {
    svg::Panel p;
    p.title = frameTitle(v);
    p.x.label = "plane (1 = lips)";
    p.y.label = "area (mm^2)";
    p.y.lo = 0;
    p.legend = svg::Legend::Below;
    for (const auto& [key, label, colour] : {std::tuple<const char*, const char*, const char*>{"simulated_mm2", "simulated", "#d62728"},
                                             {"measured_mm2", "measured", "#222222"}}) {
      const std::vector<double> y = html::doubles(member(v, key));
      if (y.empty()) continue;
      std::vector<double> x;
      for (std::size_t k = 0; k < y.size(); ++k) x.push_back(k + 1.0);
      svg::Series s = line(label, colour, x, y);
      s.markers = true;
      p.series.push_back(std::move(s));
    }
    p.x.lo = 1;
    if (!p.series.empty()) f.panels.push_back(std::move(p));
  }
  return f;
}

svg::Figure formantTracksFigure(const Json& results) {
  const Json& pf = member(member(results, "formants"), "per_frame");
  const std::vector<double> t = html::doubles(member(pf, "time_s"));
  if (t.empty()) return {};
  svg::Panel p = timePanel(results, "frequency (Hz)");
  p.legend = svg::Legend::Right;
  for (const auto& [key, what, dash] : {std::tuple<const char*, const char*, const char*>{"simulated_hz", "simulated", ""},
                                        {"measured_hz", "measured", "5,3"}}) {
    const Json& rows = member(pf, key);
    if (!rows.is_array() || rows.size() != t.size()) continue;
    for (int k = 0; k < 3; ++k) {
      std::vector<double> y;
      for (const Json& r : rows) y.push_back(r.is_array() && r.size() > static_cast<std::size_t>(k) && r[k].is_number() ? r[k].get<double>() : NAN);
      p.series.push_back(line("F" + std::to_string(k + 1) + " " + what, palette[k], t, y, dash));
    }
  }
  return onePanel(std::move(p), 260);
}

svg::Figure qualityFigure(const Json& results) {
  svg::Figure f = twoColumns(200);
  for (const Json& q : member(member(results, "registration"), "quality")) {
    svg::Panel p;
    p.title = str(member(q, "component"), "?") + " (" + str(member(q, "measure"), "shape") + ")";
    p.x.label = "element shape measure";
    p.y.label = "elements";
    p.legend = svg::Legend::Below;
    for (const auto& [key, colour] : {std::pair<const char*, const char*>{"template", "#888888"}, {"registered", "#1f77b4"}}) {
      const Json& h = member(q, key);
      svg::Series s;
      s.style = svg::Style::Step;
      s.colour = colour;
      s.x = html::doubles(member(h, "edges"));
      s.y = html::doubles(member(h, "counts"));
      if (s.y.empty() || s.x.size() != s.y.size() + 1) continue;
      s.label = key;
      if (member(h, "mean").is_number()) s.label += ": mean " + html::fixed(member(h, "mean").get<double>(), 3);
      if (member(h, "min").is_number()) s.label += ", min " + html::fixed(member(h, "min").get<double>(), 3);
      p.series.push_back(std::move(s));
    }
    if (!p.series.empty()) f.panels.push_back(std::move(p));
  }
  return f;
}

svg::Figure midsagittalFigure(const Json& results) {
  const Json& m = member(results, "midsagittal");
  svg::Figure f = twoColumns(340);
  // Every member of a key frame (or of tf1_surfaces) that is an array of polylines is drawn.
  auto addPolylines = [](svg::Panel& p, const Json& set, bool reference) {
    int k = 0;
    bool referenceLabelled = false;
    for (auto it = set.begin(); it != set.end(); ++it) {
      if (!set.is_object() || !it.value().is_array()) continue;
      const std::string colour = reference ? "#aaaaaa" : palette[k++ % 8];
      bool first = true;
      for (const Json& pl : it.value()) {
        if (!pl.is_array()) continue;
        svg::Series s;
        s.colour = colour;
        s.width = reference ? 1.0 : 1.6;
        if (reference) s.dash = "4,2";
        for (const Json& pt : pl)
          if (pt.is_array() && pt.size() >= 2 && pt[0].is_number() && pt[1].is_number()) {
            s.x.push_back(pt[0].get<double>());
            s.y.push_back(pt[1].get<double>());
          }
        if (s.x.empty()) continue;
        if (first && !reference) s.label = "model " + it.key();
        if (reference && !referenceLabelled) s.label = "TF1 surfaces", referenceLabelled = true;
        first = false;
        p.series.push_back(std::move(s));
      }
    }
  };
  for (const Json& k : member(m, "key_frames")) {
    svg::Panel p;
    p.title = frameTitle(k);
    p.x.label = "x (mm)";
    p.y.label = "z (mm)";
    p.equalAspect = true;
    p.legend = svg::Legend::Below;
    addPolylines(p, member(m, "tf1_surfaces"), true);
    addPolylines(p, k, false);
    if (!p.series.empty()) f.panels.push_back(std::move(p));
  }
  return f;
}

}  // namespace orosim::run
