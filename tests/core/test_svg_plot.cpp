// The one SVG plot writer: ticks, ranges, the aspect rule, step series, gaps, escaping.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "src/core/error.h"
#include "src/core/svg_plot.h"

using namespace orosim;
namespace svg = orosim::core::svg;

namespace {
int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST(SvgPlot, TickStepsAreOneTwoFiveTimesAPowerOfTen) {
  EXPECT_DOUBLE_EQ(svg::tickStep(0, 10, 5), 2);
  EXPECT_DOUBLE_EQ(svg::tickStep(0, 1, 6), 0.2);
  EXPECT_DOUBLE_EQ(svg::tickStep(0, 5000, 8), 1000);
  EXPECT_DOUBLE_EQ(svg::tickStep(0, 0.3, 6), 0.05);
  EXPECT_DOUBLE_EQ(svg::tickStep(3, 3, 6), 1);  // empty range: no division by zero
}

TEST(SvgPlot, RangesFollowDataRoundingAndAspect) {
  svg::Panel p;
  p.series.push_back({"a", "#000", {0.3, 9.2}, {-1.3, 4.1}});
  svg::Ranges r = svg::panelRanges(p, 500, 300);
  EXPECT_DOUBLE_EQ(r.xlo, 0);
  EXPECT_DOUBLE_EQ(r.xhi, 10);
  EXPECT_DOUBLE_EQ(r.ylo, -2);
  EXPECT_DOUBLE_EQ(r.yhi, 5);
  p.x.lo = 0.3, p.x.hi = 9.2;  // fixed: kept as given
  r = svg::panelRanges(p, 500, 300);
  EXPECT_DOUBLE_EQ(r.xlo, 0.3);
  EXPECT_DOUBLE_EQ(r.xhi, 9.2);
  p.equalAspect = true;  // one unit as long in x as in y
  r = svg::panelRanges(p, 500, 300);
  EXPECT_NEAR((r.xhi - r.xlo) / 500, (r.yhi - r.ylo) / 300, 1e-12);
  EXPECT_LE(r.xlo, 0.3);
  EXPECT_LE(r.ylo, -2);
  EXPECT_GE(r.yhi, 5);
}

TEST(SvgPlot, RendersSeriesLegendMarksAndPanels) {
  svg::Figure f;
  f.title = "T <&>";
  f.columns = 2;
  for (int k = 0; k < 3; ++k) {
    svg::Panel p;
    p.title = "panel " + std::to_string(k);
    p.x.label = "x (s)";
    p.y.label = "y";
    p.marks = {{0.5, "TF\"8\""}};
    svg::Series line{"line", "#d62728", {0, 0.5, NAN, 1}, {0, 1, 1, 2}};
    line.cssClass = "exciter";
    line.data = {{"exciter", "GGA"}};
    svg::Series step{"hist", "#1f77b4", {0, 0.25, 0.5}, {3, 5}, svg::Style::Step};
    svg::Series dots{"", "#2ca02c", {0.1, 0.2}, {1, 1.5}, svg::Style::Scatter};
    p.series = {line, step, dots};
    f.panels.push_back(p);
  }
  const std::string s = svg::render(f);
  EXPECT_EQ(s.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"figure\"", 0), 0u);
  EXPECT_EQ(count(s, "<g class=\"panel\">"), 3);
  EXPECT_NE(s.find(">T &lt;&amp;&gt;</text>"), std::string::npos);
  EXPECT_NE(s.find(">TF&quot;8&quot;</text>"), std::string::npos);
  EXPECT_EQ(count(s, "<polyline class=\"exciter\" data-exciter=\"GGA\" fill=\"none\" stroke=\"#d62728\""), 6);  // NaN splits: 2 per panel
  EXPECT_EQ(count(s, "r=\"3\" fill=\"#2ca02c\""), 6);
  EXPECT_EQ(count(s, ">hist</text>"), 3);  // legend: the unlabelled scatter is not in it
  EXPECT_EQ(count(s, ">line</text>"), 3);
  // Two columns, two rows: the second row's panel below the first.
  const std::regex w("width=\"([0-9.]+)\" height=\"([0-9.]+)\" viewBox");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s, m, w));
  EXPECT_DOUBLE_EQ(std::stod(m[1]), 2 * (f.marginLeft + f.plotWidth + f.marginRight));
  EXPECT_DOUBLE_EQ(std::stod(m[2]), 30 + 2 * (f.marginTop + f.plotHeight + f.marginBottom));
  // The step outline: baseline, then each bin's top edge, then baseline again.
  const std::size_t at = s.find("stroke=\"#1f77b4\"");
  const std::string pts = s.substr(s.find("points=\"", at) + 8, s.find('"', s.find("points=\"", at) + 8) - s.find("points=\"", at) - 8);
  EXPECT_EQ(count(pts, ",") , 6);
  f.xmlDeclaration = true;
  EXPECT_EQ(svg::render(f).rfind("<?xml", 0), 0u);
  // A legend below the axis: the panels grow by a row per entry (two labelled series).
  for (svg::Panel& p : f.panels) p.legend = svg::Legend::Below;
  const std::string below = svg::render(f);
  ASSERT_TRUE(std::regex_search(below, m, w));
  EXPECT_DOUBLE_EQ(std::stod(m[2]), 30 + 2 * (f.marginTop + f.plotHeight + f.marginBottom + 2 * 14 + 4));
}

TEST(SvgPlot, MismatchedSeriesSizesAreAnInputError) {
  svg::Figure f;
  svg::Panel p;
  p.series.push_back({"bad", "#000", {0, 1, 2}, {0, 1}});
  f.panels.push_back(p);
  EXPECT_THROW(svg::render(f), InputError);
  f.panels[0].series[0].style = svg::Style::Step;  // a step series wants one edge more: fine
  EXPECT_NO_THROW(svg::render(f));
  f.panels[0].series[0].y = {1, 2, 3};
  EXPECT_THROW(svg::render(f), InputError);
}
