// Line and scatter plots as SVG, readable at a glance (axes with units, ticks, legend):
// the rate–distortion figures of `viaface viapoint sweep`.
#pragma once

#include <string>
#include <vector>

namespace viaface::render {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;  // same length; non-finite points are skipped
  std::string colour;        // "#rrggbb"; empty = next of a colour-blind-safe palette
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
  int width = 820;
  int height = 560;
  std::vector<PlotGuide> x_guides;
};

/// The whole SVG document. Throws std::invalid_argument on no finite points, or a
/// non-positive value on a log axis.
std::string RenderSvgPlot(const std::vector<PlotSeries>& series, const PlotOptions& options);

}  // namespace viaface::render
