// `orosim compare RUN_A RUN_B`: two runs' results side by side (the seeds' motor-equivalence
// discussion: different anatomy, different activations for the same utterance).
#include <algorithm>
#include <cmath>
#include <set>

#include "src/core/error.h"
#include "src/run/html.h"
#include "src/run/report.h"
#include "src/run/report_figures.h"

namespace orosim::run {

namespace {

using html::cell;
using html::escape;
using html::member;
using html::naCell;
namespace svg = core::svg;

std::string str(const Json& j, const std::string& fallback = "n/a") { return j.is_string() ? j.get<std::string>() : fallback; }

void checkResults(const Json& r, const char* which) {
  if (!r.is_object() || member(r, "format") != "orosim-results")
    throw InputError(std::string("compare: run ") + which + " is not an orosim-results object (\"format\": \"orosim-results\" expected)");
}

// Linear interpolation in an increasing t; NaN outside.
double interpolate(const std::vector<double>& t, const std::vector<double>& y, double x) {
  if (t.empty() || x < t.front() || x > t.back()) return NAN;
  const std::size_t i = std::upper_bound(t.begin(), t.end(), x) - t.begin();
  if (i == 0) return y[0];
  if (i >= t.size()) return y.back();
  const double w = (x - t[i - 1]) / (t[i] - t[i - 1]);
  return (1 - w) * y[i - 1] + w * y[i];
}

std::vector<double> column(const std::vector<std::vector<double>>& rows, std::size_t k) {
  std::vector<double> c;
  for (const auto& r : rows) c.push_back(k < r.size() ? r[k] : NAN);
  return c;
}

Json meanOf(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? Json(s / n) : Json();
}

Json correlations(const Json& a, const Json& b) {
  const std::vector<std::string> na = exciterNames(a), nb = exciterNames(b);
  const std::vector<double> ta = html::doubles(member(member(a, "activations"), "time_s"));
  const std::vector<double> tb = html::doubles(member(member(b, "activations"), "time_s"));
  const auto ra = activationRows(a), rb = activationRows(b);
  std::vector<std::string> names = na;
  for (const std::string& n : nb)
    if (std::find(na.begin(), na.end(), n) == na.end()) names.push_back(n);
  Json out = Json::array();
  for (const std::string& n : names) {
    const auto ia = std::find(na.begin(), na.end(), n), ib = std::find(nb.begin(), nb.end(), n);
    Json e = {{"exciter", n}, {"r", nullptr}, {"mean_a", nullptr}, {"mean_b", nullptr}, {"samples", 0}};
    std::vector<double> ca, cb;
    if (ia != na.end() && ra.size() == ta.size()) e["mean_a"] = meanOf(ca = column(ra, ia - na.begin()));
    if (ib != nb.end() && rb.size() == tb.size()) e["mean_b"] = meanOf(cb = column(rb, ib - nb.begin()));
    if (!ca.empty() && !cb.empty()) {
      std::vector<double> x, y;
      for (std::size_t i = 0; i < ta.size(); ++i) {
        const double v = interpolate(tb, cb, ta[i]);
        if (std::isfinite(ca[i]) && std::isfinite(v)) x.push_back(ca[i]), y.push_back(v);
      }
      e["samples"] = x.size();
      if (x.size() >= 3) {
        double mx = 0, my = 0;
        for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
        mx /= x.size(), my /= y.size();
        double sxy = 0, sxx = 0, syy = 0;
        for (std::size_t i = 0; i < x.size(); ++i)
          sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx), syy += (y[i] - my) * (y[i] - my);
        if (sxx > 1e-24 && syy > 1e-24) e["r"] = std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
      }
    }
    out.push_back(std::move(e));
  }
  return out;
}

// Index of the element of arr whose `key` member equals value; -1 when none.
int findBy(const Json& arr, const std::string& key, const std::string& value) {
  if (!arr.is_array()) return -1;
  for (std::size_t i = 0; i < arr.size(); ++i)
    if (member(arr[i], key) == value) return static_cast<int>(i);
  return -1;
}

// The labels of both arrays' elements, A's order first.
std::vector<std::string> labels(const Json& a, const Json& b, const std::string& key) {
  std::vector<std::string> out;
  for (const Json* arr : {&a, &b})
    if (arr->is_array())
      for (const Json& e : *arr) {
        const std::string l = str(member(e, key), "?");
        if (std::find(out.begin(), out.end(), l) == out.end()) out.push_back(l);
      }
  return out;
}

// A number of run `run` ("a" or "b") at element i of PATH's array; n/a when i < 0.
std::string num(const Json& J, const std::string& run, const std::string& array, int i, const std::string& rest, int decimals,
                const std::string& tag = "td") {
  if (i < 0) return naCell(tag);
  return html::number(J, run + "." + array + "." + std::to_string(i) + "." + rest, decimals, tag);
}
std::string meanStd(const Json& J, const std::string& run, const std::string& array, int i, const std::string& stem, int decimals) {
  if (i < 0) return naCell();
  const std::string p = run + "." + array + "." + std::to_string(i) + "." + stem;
  return html::meanStd(J, p + "mean_mm", p + "std_mm", decimals);
}

std::string registrationTable(const Json& J) {
  const Json &ca = member(member(member(J, "a"), "registration"), "components"), &cb = member(member(member(J, "b"), "registration"), "components");
  std::string o = "<table id=\"compare-registration\">\n<caption>Registration error per component, mm (mean &#177; std)</caption>\n"
                  "<thead><tr><th>component</th><th>A before</th><th>A after</th><th>B before</th><th>B after</th></tr></thead>\n<tbody>\n";
  for (const std::string& name : labels(ca, cb, "name")) {
    const int ia = findBy(ca, "name", name), ib = findBy(cb, "name", name);
    o += "<tr>" + cell(name) + meanStd(J, "a", "registration.components", ia, "before_", 2) +
         meanStd(J, "a", "registration.components", ia, "after_", 2) + meanStd(J, "b", "registration.components", ib, "before_", 2) +
         meanStd(J, "b", "registration.components", ib, "after_", 2) + "</tr>\n";
  }
  return o + "</tbody></table>\n";
}

std::string trackingTable(const Json& J) {
  std::string o = "<table id=\"compare-tracking\">\n<caption>Tracking error, mm (mean &#177; std over the targets)</caption>\n"
                  "<thead><tr><th></th><th>A tongue</th><th>B tongue</th><th>A jaw</th><th>B jaw</th></tr></thead>\n<tbody>\n"
                  "<tr><th>all TFs</th>" +
                  html::meanStd(J, "a.tracking.tongue_mean_mm", "a.tracking.tongue_std_mm", 2) +
                  html::meanStd(J, "b.tracking.tongue_mean_mm", "b.tracking.tongue_std_mm", 2) +
                  html::meanStd(J, "a.tracking.jaw_mean_mm", "a.tracking.jaw_std_mm", 2) +
                  html::meanStd(J, "b.tracking.jaw_mean_mm", "b.tracking.jaw_std_mm", 2) + "</tr>\n";
  const Json &ka = member(member(member(J, "a"), "tracking"), "key_frames"), &kb = member(member(member(J, "b"), "tracking"), "key_frames");
  for (const std::string& l : labels(ka, kb, "label")) {
    const int ia = findBy(ka, "label", l), ib = findBy(kb, "label", l);
    o += "<tr>" + cell(l, "th") + meanStd(J, "a", "tracking.key_frames", ia, "tongue.", 2) +
         meanStd(J, "b", "tracking.key_frames", ib, "tongue.", 2) + meanStd(J, "a", "tracking.key_frames", ia, "jaw.", 2) +
         meanStd(J, "b", "tracking.key_frames", ib, "jaw.", 2) + "</tr>\n";
  }
  return o + "</tbody></table>\n";
}

std::string formantTable(const Json& J) {
  std::string o = "<table id=\"compare-formants\">\n<caption>Formants at the vowel TFs, simulated (Hz) and error vs measured (%)"
                  "</caption>\n<thead><tr><th rowspan=\"2\">vowel</th>";
  for (int k = 1; k <= 3; ++k) o += "<th colspan=\"4\">F" + std::to_string(k) + "</th>";
  o += "</tr><tr>";
  for (int k = 1; k <= 3; ++k) o += "<th>A</th><th>B</th><th>A error %</th><th>B error %</th>";
  o += "</tr></thead>\n<tbody>\n";
  const Json &va = member(member(member(J, "a"), "formants"), "vowels"), &vb = member(member(member(J, "b"), "formants"), "vowels");
  for (const std::string& l : labels(va, vb, "label")) {
    const int ia = findBy(va, "label", l), ib = findBy(vb, "label", l);
    o += "<tr>" + cell(l);
    for (int k = 0; k < 3; ++k) {
      const std::string n = std::to_string(k);
      o += num(J, "a", "formants.vowels", ia, "simulated_hz." + n, 0) + num(J, "b", "formants.vowels", ib, "simulated_hz." + n, 0) +
           num(J, "a", "formants.vowels", ia, "error_percent." + n, 1) + num(J, "b", "formants.vowels", ib, "error_percent." + n, 1);
    }
    o += "</tr>\n";
  }
  o += "<tr><th>mean |error| %</th><td colspan=\"2\"></td>" + html::number(J, "a.formants.mean_abs_error_percent", 1) +
       html::number(J, "b.formants.mean_abs_error_percent", 1) + "<td colspan=\"8\"></td></tr>\n";
  return o + "</tbody></table>\n";
}

// Both runs' activations, one panel per muscle group on shared axes: A solid, B dashed.
svg::Figure overlayFigure(const Json& a, const Json& b) {
  const svg::Figure fa = activationsFigure(a), fb = activationsFigure(b);
  svg::Figure f = fa.panels.empty() ? fb : fa;
  f.panels.clear();
  f.plotHeight = 170;
  f.legendWidth = 180;
  double lo = INFINITY, hi = -INFINITY;
  for (const svg::Figure* g : {&fa, &fb})
    for (const svg::Panel& p : g->panels) lo = std::min(lo, p.x.lo), hi = std::max(hi, p.x.hi);
  std::vector<std::string> titles;
  for (const svg::Figure* g : {&fa, &fb})
    for (const svg::Panel& p : g->panels)
      if (std::find(titles.begin(), titles.end(), p.title) == titles.end()) titles.push_back(p.title);
  for (const std::string& title : titles) {
    svg::Panel out;
    std::set<std::pair<std::string, double>> marks;
    for (const auto& [g, run] : {std::pair<const svg::Figure*, const char*>{&fa, "A"}, {&fb, "B"}})
      for (const svg::Panel& p : g->panels) {
        if (p.title != title) continue;
        if (out.series.empty() && out.title.empty()) out = p, out.series.clear(), out.marks.clear();
        for (const svg::Mark& m : p.marks)
          if (marks.insert({m.label, m.x}).second) out.marks.push_back(m);
        for (svg::Series s : p.series) {
          s.label += std::string(" (") + run + ")";
          s.data.push_back({"run", run});
          if (std::string(run) == "B") s.dash = s.dash.empty() ? "6,3" : "2,2";
          out.series.push_back(std::move(s));
        }
      }
    out.x.lo = lo, out.x.hi = hi;
    f.panels.push_back(std::move(out));
  }
  return f;
}

std::string activeTable(const Json& J, const std::string& run, const std::string& name) {
  const Json& r = member(J, run);
  const std::vector<std::string> names = exciterNames(r);
  std::string o = "<table id=\"compare-active-" + run + "\">\n<caption>" + escape(name) +
                  ": active muscles per phoneme (activation &gt;= 0.05)</caption>\n<thead><tr><th>phoneme</th>"
                  "<th>active muscles (activation)</th></tr></thead>\n<tbody>\n";
  const Json& ph = member(member(r, "activations"), "per_phoneme");
  for (std::size_t i = 0; i < ph.size(); ++i) {
    o += "<tr>" + cell(str(member(ph[i], "label"))) + "<td>" +
         html::activeMuscles(J, run + ".activations.per_phoneme." + std::to_string(i), names) + "</td></tr>\n";
  }
  if (!ph.is_array() || ph.empty()) o += "<tr>" + naCell() + naCell() + "</tr>\n";
  return o + "</tbody></table>\n";
}

std::string correlationTable(const Json& J) {
  std::string o = "<table id=\"compare-correlation\">\n<caption>Per exciter: correlation of the two runs' activation time courses "
                  "(B interpolated at A's times) and mean activations</caption>\n<thead><tr><th>exciter</th><th>r</th>"
                  "<th>mean A</th><th>mean B</th><th>samples</th></tr></thead>\n<tbody>\n";
  const Json& c = member(J, "correlation");
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::string p = "correlation." + std::to_string(i) + ".";
    o += "<tr>" + cell(str(member(c[i], "exciter"))) + html::number(J, p + "r", 2) + html::number(J, p + "mean_a", 3) +
         html::number(J, p + "mean_b", 3) + html::number(J, p + "samples", 0) + "</tr>\n";
  }
  return o + "</tbody></table>\n";
}

}  // namespace

Json compareJson(const Json& a, const Json& b) {
  checkResults(a, "A");
  checkResults(b, "B");
  Json j;
  j["format"] = "orosim-compare";
  j["version"] = 1;
  j["a"] = a;
  j["b"] = b;
  j["correlation"] = correlations(a, b);
  return j;
}

std::string compareHtml(const Json& a, const Json& b) {
  const Json J = compareJson(a, b);
  const std::string nameA = str(member(member(a, "speaker"), "name"), "A"), nameB = str(member(member(b, "speaker"), "name"), "B");
  std::string o = html::pageStart("orosim compare: " + nameA + " vs " + nameB);
  o += "<h1>orosim compare: A = " + escape(nameA) + ", B = " + escape(nameB) + "</h1>\n";
  o += "<table id=\"compare-speakers\"><thead><tr><th></th><th>A</th><th>B</th></tr></thead>\n<tbody>\n";
  for (const char* k : {"name", "dataset", "utterance"})
    o += "<tr><th>" + std::string(k) + "</th>" + cell(str(member(member(a, "speaker"), k))) + cell(str(member(member(b, "speaker"), k))) + "</tr>\n";
  o += "<tr><th>TFs</th>" + html::number(J, "a.speaker.frames", 0) + html::number(J, "b.speaker.frames", 0) + "</tr>\n";
  o += "<tr><th>orosim</th>" + cell(str(member(a, "orosim_version"))) + cell(str(member(b, "orosim_version"))) + "</tr>\n";
  o += "</tbody></table>\n";
  o += "<section id=\"registration\">\n<h2>Registration</h2>\n" + registrationTable(J) + "</section>\n";
  o += "<section id=\"tracking\">\n<h2>Tracking error</h2>\n" + trackingTable(J) + "</section>\n";
  o += "<section id=\"formants\">\n<h2>Formants</h2>\n" + formantTable(J) + "</section>\n";
  o += "<section id=\"activations\">\n<h2>Muscle activations</h2>\n" +
       html::figure("fig-compare-activations", overlayFigure(a, b),
                    "Activations per muscle group, A solid, B dashed, on shared axes; dashed vertical lines: key frames") +
       "<div class=\"side\">\n" + activeTable(J, "a", "A = " + nameA) + activeTable(J, "b", "B = " + nameB) + "</div>\n" +
       correlationTable(J) + "</section>\n";
  return o + html::pageEnd();
}

}  // namespace orosim::run
