// Line and scatter plots as SVG, readable at a glance (axes with units, ticks, legend):
// the rate–distortion figures of `viaface viapoint sweep`.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace viaface::render {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;  // same length; non-finite points are skipped (the line breaks there)
  std::string colour;        // "#rrggbb"; empty = next of a colour-blind-safe palette (Okabe–Ito)
  bool line = true;
  bool points = true;
};

/// A labelled vertical guide line (e.g. "100 bps, the paper's claim").
struct PlotGuide {
  double x = 0;
  std::string label;
};

struct PlotOptions {
  std::string title;
  std::string x_label;  // with units, e.g. "bit rate (bits per second)"
  std::string y_label;
  bool log_x = false;
  bool log_y = false;
  int width = 820;   // px, ≥ 300
  int height = 560;  // px, ≥ 200
  std::vector<PlotGuide> x_guides;
  /// Axis ranges; NaN = automatic (linear: widened to round tick values; log: to whole
  /// decades). Automatic x ranges include the guides.
  double x_min = std::numeric_limits<double>::quiet_NaN();
  double x_max = std::numeric_limits<double>::quiet_NaN();
  double y_min = std::numeric_limits<double>::quiet_NaN();
  double y_max = std::numeric_limits<double>::quiet_NaN();
};

/// The whole SVG document (UTF-8). The plot area is the <rect id="plot-area">; data map
/// linearly (or by log10 on a log axis) from the axis ranges onto it, y upwards. Each run of
/// finite points of a series is one <polyline>. Throws std::invalid_argument on no finite
/// points, x and y of different lengths, a non-positive value (or range) on a log axis, an
/// empty or reversed range, a colour that is not #rrggbb, or a size below the minimum.
std::string RenderSvgPlot(const std::vector<PlotSeries>& series, const PlotOptions& options);

}  // namespace viaface::render
