// One small writer of line, step and scatter plots as self-contained SVG: series (label,
// colour, x, y), axes with round ticks and labels, a legend, dashed vertical marks (key
// frames), one or more panels in a grid. The acoustics plots, the inverse activation figure
// and the run report draw with it, so every figure shares one look and one escaping rule.
#pragma once
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace orosim::core::svg {

enum class Style {
  Line,     // a polyline through the points
  Step,     // a histogram outline: x holds bin edges (one more than y), y the bin values
  Scatter,  // circles only
};

struct Series {
  std::string label;  // legend text; empty: not in the legend
  std::string colour = "#1f77b4";
  std::vector<double> x, y;
  Style style = Style::Line;
  bool markers = false;  // circles at the points of a Line
  std::string dash;      // stroke-dasharray, e.g. "5,2"; empty: solid
  double width = 1.5;
  std::string cssClass;                                    // class attribute of the drawn element
  std::vector<std::pair<std::string, std::string>> data;   // data-NAME="VALUE" attributes
};

struct Axis {
  std::string label;
  double lo = std::numeric_limits<double>::quiet_NaN();  // NaN: from the data
  double hi = std::numeric_limits<double>::quiet_NaN();
  bool roundRange = true;     // widen a range taken from the data to whole tick steps
  std::vector<double> ticks;  // explicit tick positions; empty: round steps (1, 2, 5 x 10^k)
  int tickCount = 6;          // about this many automatic ticks
  bool grid = true;           // light grid lines at the ticks
};

// A dashed vertical line across the panel at x, labelled at the top.
struct Mark {
  double x = 0;
  std::string label;
};

// Right: a column beside the plot area; Inside: a box in its top right corner; Below: rows
// under the x axis label (the panel grows to hold them).
enum class Legend { Right, Inside, Below, None };

struct Panel {
  std::string title;  // bold, above the plot area
  Axis x, y;
  std::vector<Series> series;
  std::vector<Mark> marks;
  Legend legend = Legend::Inside;
  bool equalAspect = false;  // one unit in x as long as one in y (the ranges widen to fit)
};

struct Figure {
  std::string title;  // centred on top; empty: none
  std::vector<Panel> panels;
  int columns = 1;           // panels per row
  double plotWidth = 560;    // plot area of one panel, px
  double plotHeight = 300;
  double marginLeft = 70, marginRight = 20, marginTop = 26, marginBottom = 46;  // around each plot area
  double legendWidth = 170;  // with Legend::Right
  double fontSize = 12;
  bool xmlDeclaration = false;        // for a standalone .svg file; off for inline HTML
  std::string cssClass = "figure";    // class attribute of the <svg>
};

// The SVG document. Non-finite points are skipped (a Line breaks there).
std::string render(const Figure& figure);
// Text and attribute escaping for XML and HTML (< > & " ').
std::string escape(const std::string& text);
// Round tick spacing (1, 2, 5 x 10^k) for about n ticks over [lo, hi].
double tickStep(double lo, double hi, int n);
// The panel's axis ranges after the data, the rounding and the aspect rule (for tests).
struct Ranges {
  double xlo, xhi, ylo, yhi;
};
Ranges panelRanges(const Panel& panel, double plotWidth, double plotHeight);

}  // namespace orosim::core::svg
