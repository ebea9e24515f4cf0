#include "src/core/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "src/core/error.h"

namespace orosim::core::svg {

namespace {

std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

// A tick label: as many decimals as the step needs (0.25 -> 2, 5 -> 0), %g for explicit ticks.
std::string tickLabel(double v, double step) {
  char b[40];
  if (step <= 0) {
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }
  int d = 0;
  while (d < 6 && std::abs(step * std::pow(10.0, d) - std::round(step * std::pow(10.0, d))) > 1e-6 * std::pow(10.0, d) * step)
    ++d;
  if (std::abs(v) < 1e-9 * step) v = 0;  // no "-0"
  std::snprintf(b, sizeof b, "%.*f", d, v);
  return b;
}

void checkSeries(const Series& s) {
  const bool step = s.style == Style::Step;
  if (step ? (s.x.size() != s.y.size() + 1 && !(s.x.empty() && s.y.empty())) : s.x.size() != s.y.size())
    throw InputError("svg plot: series '" + s.label + "' has " + std::to_string(s.x.size()) + " x for " +
                     std::to_string(s.y.size()) + " y values" + (step ? " (a step series needs one bin edge more)" : ""));
}

void widen(double& lo, double& hi) {
  if (!(hi > lo)) {
    const double d = std::max(1.0, 0.1 * std::abs(lo));
    lo -= d;
    hi += d;
  }
}

std::vector<double> ticksOf(const Axis& a, double lo, double hi, double& step) {
  if (!a.ticks.empty()) {
    step = 0;
    std::vector<double> t;
    for (double v : a.ticks)
      if (v >= lo - 1e-9 * (hi - lo) && v <= hi + 1e-9 * (hi - lo)) t.push_back(v);
    return t;
  }
  step = tickStep(lo, hi, a.tickCount);
  std::vector<double> t;
  for (long k = static_cast<long>(std::ceil(lo / step - 1e-9)); k * step <= hi + 1e-9 * step; ++k) t.push_back(k * step);
  return t;
}

}  // namespace

std::string escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

double tickStep(double lo, double hi, int n) {
  const double raw = (hi - lo) / std::max(1, n);
  if (!(raw > 0) || !std::isfinite(raw)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw * (1 - 1e-12)) return m * p;
  return 10 * p;
}

Ranges panelRanges(const Panel& p, double plotW, double plotH) {
  double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  for (const Series& s : p.series) {
    checkSeries(s);
    for (double v : s.x)
      if (std::isfinite(v)) xlo = std::min(xlo, v), xhi = std::max(xhi, v);
    for (double v : s.y)
      if (std::isfinite(v)) ylo = std::min(ylo, v), yhi = std::max(yhi, v);
    if (s.style == Style::Step && !s.y.empty()) ylo = std::min(ylo, 0.0), yhi = std::max(yhi, 0.0);
  }
  if (xlo > xhi) xlo = 0, xhi = 1;
  if (ylo > yhi) ylo = 0, yhi = 1;
  auto axis = [](const Axis& a, double& lo, double& hi) {
    const bool fixedLo = std::isfinite(a.lo), fixedHi = std::isfinite(a.hi);
    if (fixedLo) lo = a.lo;
    if (fixedHi) hi = a.hi;
    widen(lo, hi);
    if (a.roundRange && a.ticks.empty()) {
      const double st = tickStep(lo, hi, a.tickCount);
      if (!fixedLo) lo = std::floor(lo / st + 1e-9) * st;
      if (!fixedHi) hi = std::ceil(hi / st - 1e-9) * st;
    }
  };
  axis(p.x, xlo, xhi);
  axis(p.y, ylo, yhi);
  if (p.equalAspect) {
    const double s = std::max((xhi - xlo) / plotW, (yhi - ylo) / plotH);
    const double cx = 0.5 * (xlo + xhi), cy = 0.5 * (ylo + yhi);
    xlo = cx - 0.5 * s * plotW, xhi = cx + 0.5 * s * plotW;
    ylo = cy - 0.5 * s * plotH, yhi = cy + 0.5 * s * plotH;
  }
  return {xlo, xhi, ylo, yhi};
}

std::string render(const Figure& f) {
  const int columns = std::max(1, f.columns);
  const int rows = static_cast<int>((f.panels.size() + columns - 1) / columns);
  bool legendRight = false;
  int legendRows = 0;  // the most entries of a Below legend
  for (const Panel& p : f.panels) {
    legendRight = legendRight || p.legend == Legend::Right;
    if (p.legend == Legend::Below)
      legendRows = std::max<int>(legendRows, std::count_if(p.series.begin(), p.series.end(), [](const Series& s) { return !s.label.empty(); }));
  }
  const double cellW = f.marginLeft + f.plotWidth + f.marginRight + (legendRight ? f.legendWidth : 0);
  const double cellH = f.marginTop + f.plotHeight + f.marginBottom + (legendRows ? 14.0 * legendRows + 4 : 0);
  const double titleH = f.title.empty() ? 0 : 30;
  const double W = columns * cellW, H = titleH + std::max(1, rows) * cellH;
  std::ostringstream o;
  if (f.xmlDeclaration) o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\"" << (f.cssClass.empty() ? "" : " class=\"" + escape(f.cssClass) + "\"")
    << " width=\"" << fmt(W) << "\" height=\"" << fmt(H) << "\" viewBox=\"0 0 " << fmt(W) << " " << fmt(H)
    << "\" font-family=\"sans-serif\" font-size=\"" << f.fontSize << "\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!f.title.empty())
    o << "<text x=\"" << fmt(W / 2) << "\" y=\"22\" text-anchor=\"middle\" font-size=\"" << f.fontSize + 3 << "\">"
      << escape(f.title) << "</text>\n";
  for (std::size_t pi = 0; pi < f.panels.size(); ++pi) {
    const Panel& p = f.panels[pi];
    const double L = (pi % columns) * cellW + f.marginLeft, T = titleH + (pi / columns) * cellH + f.marginTop;
    const double R = L + f.plotWidth, B = T + f.plotHeight;
    const Ranges r = panelRanges(p, f.plotWidth, f.plotHeight);
    auto X = [&](double x) { return std::clamp(L + (x - r.xlo) / (r.xhi - r.xlo) * f.plotWidth, L, R); };
    auto Y = [&](double y) { return std::clamp(B - (y - r.ylo) / (r.yhi - r.ylo) * f.plotHeight, T, B); };
    o << "<g class=\"panel\">\n";
    if (!p.title.empty())
      o << "<text x=\"" << fmt(L) << "\" y=\"" << fmt(T - 8) << "\" font-weight=\"bold\">" << escape(p.title) << "</text>\n";
    double xs = 0, ys = 0;
    const std::vector<double> xt = ticksOf(p.x, r.xlo, r.xhi, xs), yt = ticksOf(p.y, r.ylo, r.yhi, ys);
    for (double x : xt) {
      if (p.x.grid)
        o << "<line x1=\"" << fmt(X(x)) << "\" y1=\"" << fmt(T) << "\" x2=\"" << fmt(X(x)) << "\" y2=\"" << fmt(B)
          << "\" stroke=\"#ddd\"/>";
      o << "<line x1=\"" << fmt(X(x)) << "\" y1=\"" << fmt(B) << "\" x2=\"" << fmt(X(x)) << "\" y2=\"" << fmt(B + 5)
        << "\" stroke=\"black\"/><text x=\"" << fmt(X(x)) << "\" y=\"" << fmt(B + 17) << "\" text-anchor=\"middle\">"
        << tickLabel(x, xs) << "</text>\n";
    }
    for (double y : yt) {
      if (p.y.grid)
        o << "<line x1=\"" << fmt(L) << "\" y1=\"" << fmt(Y(y)) << "\" x2=\"" << fmt(R) << "\" y2=\"" << fmt(Y(y))
          << "\" stroke=\"#ddd\"/>";
      o << "<line x1=\"" << fmt(L - 5) << "\" y1=\"" << fmt(Y(y)) << "\" x2=\"" << fmt(L) << "\" y2=\"" << fmt(Y(y))
        << "\" stroke=\"black\"/><text x=\"" << fmt(L - 8) << "\" y=\"" << fmt(Y(y) + 4) << "\" text-anchor=\"end\">"
        << tickLabel(y, ys) << "</text>\n";
    }
    o << "<rect x=\"" << fmt(L) << "\" y=\"" << fmt(T) << "\" width=\"" << fmt(f.plotWidth) << "\" height=\"" << fmt(f.plotHeight)
      << "\" fill=\"none\" stroke=\"black\"/>\n";
    if (!p.x.label.empty())
      o << "<text x=\"" << fmt(L + f.plotWidth / 2) << "\" y=\"" << fmt(B + 33) << "\" text-anchor=\"middle\">"
        << escape(p.x.label) << "</text>\n";
    if (!p.y.label.empty()) {
      const double yx = L - f.marginLeft + 16, yy = T + f.plotHeight / 2;
      o << "<text x=\"" << fmt(yx) << "\" y=\"" << fmt(yy) << "\" text-anchor=\"middle\" transform=\"rotate(-90 " << fmt(yx)
        << " " << fmt(yy) << ")\">" << escape(p.y.label) << "</text>\n";
    }
    for (const Mark& m : p.marks) {
      if (!(m.x >= r.xlo && m.x <= r.xhi)) continue;
      o << "<line x1=\"" << fmt(X(m.x)) << "\" y1=\"" << fmt(T) << "\" x2=\"" << fmt(X(m.x)) << "\" y2=\"" << fmt(B)
        << "\" stroke=\"#555\" stroke-dasharray=\"3,3\"/><text x=\"" << fmt(X(m.x) + 2) << "\" y=\"" << fmt(T + 10)
        << "\" fill=\"#555\">" << escape(m.label) << "</text>\n";
    }
    for (const Series& s : p.series) {
      std::string attrs;
      if (!s.cssClass.empty()) attrs += " class=\"" + escape(s.cssClass) + "\"";
      for (const auto& [k, v] : s.data) attrs += " data-" + escape(k) + "=\"" + escape(v) + "\"";
      const std::string stroke = " stroke=\"" + escape(s.colour) + "\" stroke-width=\"" + fmt(s.width) + "\"" +
                                 (s.dash.empty() ? "" : " stroke-dasharray=\"" + escape(s.dash) + "\"");
      // Runs of finite points, each one polyline.
      std::vector<std::vector<std::pair<double, double>>> runs(1);
      if (s.style == Style::Step) {
        const double base = std::clamp(0.0, r.ylo, r.yhi);
        if (!s.y.empty()) runs.back().push_back({X(s.x[0]), Y(base)});
        for (std::size_t i = 0; i < s.y.size(); ++i) {
          if (!std::isfinite(s.x[i]) || !std::isfinite(s.x[i + 1]) || !std::isfinite(s.y[i])) continue;
          runs.back().push_back({X(s.x[i]), Y(s.y[i])});
          runs.back().push_back({X(s.x[i + 1]), Y(s.y[i])});
        }
        if (!s.y.empty()) runs.back().push_back({X(s.x.back()), Y(base)});
      } else {
        for (std::size_t i = 0; i < s.x.size(); ++i) {
          if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) runs.back().push_back({X(s.x[i]), Y(s.y[i])});
          else if (!runs.back().empty()) runs.emplace_back();
        }
      }
      if (s.style != Style::Scatter)
        for (const auto& run : runs) {
          if (run.empty()) continue;
          o << "<polyline" << attrs << " fill=\"none\"" << stroke << " points=\"";
          for (std::size_t i = 0; i < run.size(); ++i) o << (i ? " " : "") << fmt(run[i].first) << "," << fmt(run[i].second);
          o << "\"/>\n";
        }
      if (s.style == Style::Scatter || s.markers)
        for (const auto& run : runs)
          for (const auto& [px, py] : run)
            o << "<circle" << (s.style == Style::Scatter ? attrs : std::string()) << " cx=\"" << fmt(px) << "\" cy=\"" << fmt(py)
              << "\" r=\"3\" fill=\"" << escape(s.colour) << "\"/>\n";
    }
    if (p.legend != Legend::None) {
      // Inside: a box in the top right corner, as wide as the longest label (about 0.6 em a
      // character), over the data.
      std::size_t chars = 0;
      int entries = 0;
      for (const Series& s : p.series)
        if (!s.label.empty()) chars = std::max(chars, s.label.size()), ++entries;
      const double boxW = 30 + 0.6 * f.fontSize * chars;
      const double lx = p.legend == Legend::Right ? R + 20 : p.legend == Legend::Below ? L : R - boxW - 6;
      const double ly0 = p.legend == Legend::Right ? T + 6 : p.legend == Legend::Below ? B + f.marginBottom : T + 14;
      if (p.legend == Legend::Inside && entries > 0)
        o << "<rect class=\"legend\" x=\"" << fmt(lx - 6) << "\" y=\"" << fmt(T + 4) << "\" width=\"" << fmt(boxW + 6) << "\" height=\""
          << fmt(14.0 * entries + 6) << "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#ccc\"/>\n";
      int k = 0;
      for (const Series& s : p.series) {
        if (s.label.empty()) continue;
        const double ly = ly0 + 14 * k++;
        if (s.style == Style::Scatter)
          o << "<circle cx=\"" << fmt(lx + 9) << "\" cy=\"" << fmt(ly) << "\" r=\"3\" fill=\"" << escape(s.colour) << "\"/>";
        else
          o << "<line x1=\"" << fmt(lx) << "\" y1=\"" << fmt(ly) << "\" x2=\"" << fmt(lx + 18) << "\" y2=\"" << fmt(ly)
            << "\" stroke=\"" << escape(s.colour) << "\" stroke-width=\"2\""
            << (s.dash.empty() ? "" : " stroke-dasharray=\"" + escape(s.dash) + "\"") << "/>";
        o << "<text x=\"" << fmt(lx + 23) << "\" y=\"" << fmt(ly + 4) << "\">" << escape(s.label) << "</text>\n";
      }
    }
    o << "</g>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace orosim::core::svg
