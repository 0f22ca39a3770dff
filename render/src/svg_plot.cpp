// SVG line/scatter plots with linear or log axes. Written by hand (no plotting library) so
// that the rate–distortion figures need nothing beyond the standard library.
#include "viaface/render/svg_plot.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "markup_escape.h"

namespace viaface::render {
namespace {

// Okabe & Ito (2008), "Color Universal Design": distinguishable under the common colour-vision
// deficiencies. Yellow comes last because it is faint on white.
constexpr std::array<const char*, 8> kPalette = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                 "#E69F00", "#56B4E9", "#000000", "#F0E442"};

std::string Num(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.2f", v);
  std::string s = buffer;
  if (s == "-0.00") s = "0.00";
  return s;
}

bool IsHexColour(const std::string& colour) {
  if (colour.size() != 7 || colour[0] != '#') return false;
  return std::all_of(colour.begin() + 1, colour.end(), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); });
}

std::string Superscript(int n) {
  static const char* digits[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  std::string out = n < 0 ? "⁻" : "";
  std::string plain = std::to_string(n < 0 ? -n : n);
  for (char c : plain) out += digits[c - '0'];
  return out;
}

// A tick label: plain for 0.001 ≤ |v| < 100 000, else m×10ⁿ (or 10ⁿ).
std::string FormatValue(double v, int decimals = -1) {
  if (v == 0) return "0";
  double a = std::abs(v);
  char buffer[64];
  if (a >= 1e-3 && a < 1e5) {
    if (decimals >= 0) std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
    else std::snprintf(buffer, sizeof buffer, "%g", v);
    return buffer;
  }
  int e = static_cast<int>(std::floor(std::log10(a) + 1e-9));
  double m = v / std::pow(10.0, e);
  if (std::abs(std::abs(m) - 1.0) < 1e-9) return std::string(m < 0 ? "-" : "") + "10" + Superscript(e);
  std::snprintf(buffer, sizeof buffer, "%g", m);
  return std::string(buffer) + "×10" + Superscript(e);
}

struct Tick {
  double value;
  bool major;
  std::string label;  // empty: unlabelled
};

struct Axis {
  bool log = false;
  double lo = 0, hi = 1;  // data units
  double Transform(double v) const { return log ? std::log10(v) : v; }
  double Fraction(double v) const { return (Transform(v) - Transform(lo)) / (Transform(hi) - Transform(lo)); }
};

double NiceStep(double span, int target) {
  double raw = span / target;
  double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double norm = raw / magnitude;
  double nice = norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10;
  return nice * magnitude;
}

// Automatic range from the finite data extent [min, max]; explicit ends are kept.
Axis MakeAxis(bool log, double data_min, double data_max, double fixed_min, double fixed_max, const char* name) {
  Axis axis;
  axis.log = log;
  const std::string axis_name = name;
  if (log) {
    if (!(std::isnan(fixed_min) || fixed_min > 0) || !(std::isnan(fixed_max) || fixed_max > 0))
      throw std::invalid_argument("RenderSvgPlot: " + axis_name + " range must be positive on a log axis");
    int e_lo = static_cast<int>(std::floor(std::log10(data_min) + 1e-12));
    int e_hi = static_cast<int>(std::ceil(std::log10(data_max) - 1e-12));
    if (e_hi <= e_lo) {
      --e_lo;
      ++e_hi;
    }
    axis.lo = std::isnan(fixed_min) ? std::pow(10.0, e_lo) : fixed_min;
    axis.hi = std::isnan(fixed_max) ? std::pow(10.0, e_hi) : fixed_max;
  } else {
    double lo = data_min, hi = data_max;
    if (!std::isnan(fixed_min)) lo = fixed_min;
    if (!std::isnan(fixed_max)) hi = fixed_max;
    if (hi <= lo && std::isnan(fixed_min) && std::isnan(fixed_max)) {
      double pad = lo == 0 ? 1.0 : std::abs(lo) * 0.1;
      lo -= pad;
      hi += pad;
    }
    if (hi > lo) {
      double step = NiceStep(hi - lo, 6);
      if (std::isnan(fixed_min)) lo = std::floor(lo / step + 1e-9) * step;
      if (std::isnan(fixed_max)) hi = std::ceil(hi / step - 1e-9) * step;
    }
    axis.lo = lo;
    axis.hi = hi;
  }
  if (!(axis.hi > axis.lo) || !std::isfinite(axis.lo) || !std::isfinite(axis.hi))
    throw std::invalid_argument("RenderSvgPlot: empty or reversed " + axis_name + " range");
  // A point on the frame is half hidden: an automatic end that data touch moves out by 4 %.
  const double t_lo = axis.Transform(axis.lo), t_hi = axis.Transform(axis.hi), span = t_hi - t_lo;
  auto back = [&](double t) { return log ? std::pow(10.0, t) : t; };
  if (std::isnan(fixed_min) && axis.Transform(data_min) - t_lo < 0.02 * span) axis.lo = back(t_lo - 0.04 * span);
  if (std::isnan(fixed_max) && t_hi - axis.Transform(data_max) < 0.02 * span) axis.hi = back(t_hi + 0.04 * span);
  return axis;
}

std::vector<Tick> MakeTicks(const Axis& axis) {
  std::vector<Tick> ticks;
  const double tolerance = 1e-9;
  if (axis.log) {
    int e_lo = static_cast<int>(std::floor(std::log10(axis.lo))) - 1;
    int e_hi = static_cast<int>(std::ceil(std::log10(axis.hi))) + 1;
    auto inside = [&](double v) { return v >= axis.lo * (1 - tolerance) && v <= axis.hi * (1 + tolerance); };
    int decades_inside = 0;
    for (int e = e_lo; e <= e_hi; ++e) decades_inside += inside(std::pow(10.0, e));
    // Label the 2 and 5 subticks too when there are too few decades to read the axis by.
    const bool label_minor = decades_inside < 3;
    for (int e = e_lo; e <= e_hi; ++e) {
      double decade = std::pow(10.0, e);
      for (int m : {1, 2, 5}) {
        double v = m * decade;
        if (!inside(v)) continue;
        bool major = m == 1;
        ticks.push_back({v, major, major || label_minor ? FormatValue(v) : std::string()});
      }
    }
  } else {
    double step = NiceStep(axis.hi - axis.lo, 6);
    int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
    double first = std::ceil(axis.lo / step - tolerance) * step;
    for (int i = 0;; ++i) {
      double v = first + i * step;
      if (v > axis.hi + step * tolerance) break;
      if (std::abs(v) < step * tolerance) v = 0;
      ticks.push_back({v, true, FormatValue(v, decimals)});
    }
  }
  return ticks;
}

// Point markers differ in shape as well as colour, so series stay apart in greyscale too.
void AppendMarker(std::string& svg, int shape, double x, double y, const std::string& colour) {
  const double r = 4.0;
  switch (shape % 4) {
    case 0:
      svg += "<circle cx=\"" + Num(x) + "\" cy=\"" + Num(y) + "\" r=\"" + Num(r) + "\" fill=\"" + colour + "\"/>\n";
      break;
    case 1:
      svg += "<rect x=\"" + Num(x - r) + "\" y=\"" + Num(y - r) + "\" width=\"" + Num(2 * r) + "\" height=\"" +
             Num(2 * r) + "\" fill=\"" + colour + "\"/>\n";
      break;
    case 2:
      svg += "<polygon points=\"" + Num(x) + "," + Num(y - 1.2 * r) + " " + Num(x - 1.1 * r) + "," +
             Num(y + 0.8 * r) + " " + Num(x + 1.1 * r) + "," + Num(y + 0.8 * r) + "\" fill=\"" + colour + "\"/>\n";
      break;
    default:
      svg += "<polygon points=\"" + Num(x) + "," + Num(y - 1.3 * r) + " " + Num(x + 1.3 * r) + "," + Num(y) + " " +
             Num(x) + "," + Num(y + 1.3 * r) + " " + Num(x - 1.3 * r) + "," + Num(y) + "\" fill=\"" + colour +
             "\"/>\n";
  }
}

// Rough width of a label in px at 13 px sans-serif (no font metrics without a font library).
double TextWidth(const std::string& text, double font_px) {
  std::size_t glyphs = 0;
  for (unsigned char c : text) glyphs += (c & 0xC0) != 0x80;  // UTF-8 lead bytes
  return 0.58 * font_px * static_cast<double>(glyphs);
}

}  // namespace

std::string RenderSvgPlot(const std::vector<PlotSeries>& series, const PlotOptions& options) {
  if (options.width < 300 || options.height < 200)
    throw std::invalid_argument("RenderSvgPlot: the plot must be at least 300 × 200 px");
  const double inf = std::numeric_limits<double>::infinity();
  double x_min = inf, x_max = -inf, y_min = inf, y_max = -inf;
  for (const PlotSeries& s : series) {
    if (s.x.size() != s.y.size())
      throw std::invalid_argument("RenderSvgPlot: series '" + s.label + "' has x and y of different lengths");
    if (!s.colour.empty() && !IsHexColour(s.colour))
      throw std::invalid_argument("RenderSvgPlot: colour '" + s.colour + "' is not #rrggbb");
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      if ((options.log_x && s.x[i] <= 0) || (options.log_y && s.y[i] <= 0))
        throw std::invalid_argument("RenderSvgPlot: series '" + s.label + "' has a non-positive value on a log axis");
      x_min = std::min(x_min, s.x[i]);
      x_max = std::max(x_max, s.x[i]);
      y_min = std::min(y_min, s.y[i]);
      y_max = std::max(y_max, s.y[i]);
    }
  }
  if (!(x_min <= x_max)) throw std::invalid_argument("RenderSvgPlot: no finite points to plot");
  for (const PlotGuide& g : options.x_guides) {
    if (!std::isfinite(g.x) || (options.log_x && g.x <= 0))
      throw std::invalid_argument("RenderSvgPlot: guide '" + g.label + "' is not a valid x value");
    x_min = std::min(x_min, g.x);
    x_max = std::max(x_max, g.x);
  }
  const Axis x_axis = MakeAxis(options.log_x, x_min, x_max, options.x_min, options.x_max, "x");
  const Axis y_axis = MakeAxis(options.log_y, y_min, y_max, options.y_min, options.y_max, "y");

  // Layout: tick labels and axis titles left and below, legend to the right of the plot area.
  const double font = 13.0;
  double legend_width = 0;
  for (const PlotSeries& s : series)
    if (!s.label.empty()) legend_width = std::max(legend_width, TextWidth(s.label, font));
  if (legend_width > 0) legend_width = std::min(legend_width + 52.0, options.width / 3.0);
  const double left = 84, top = options.title.empty() ? 24 : 52, bottom = 64;
  const double right = legend_width > 0 ? legend_width + 24 : 24;
  const double px0 = left, px1 = options.width - right, py0 = top, py1 = options.height - bottom;
  auto X = [&](double v) { return px0 + x_axis.Fraction(v) * (px1 - px0); };
  auto Y = [&](double v) { return py1 - y_axis.Fraction(v) * (py1 - py0); };

  std::string svg;
  svg += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(options.width) + "\" height=\"" +
         std::to_string(options.height) + "\" viewBox=\"0 0 " + std::to_string(options.width) + " " +
         std::to_string(options.height) + "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"" +
         Num(font) + "\">\n";
  svg += "<title>" + EscapeMarkup(options.title) + "</title>\n";
  svg += "<defs><clipPath id=\"plot-clip\"><rect x=\"" + Num(px0) + "\" y=\"" + Num(py0) + "\" width=\"" +
         Num(px1 - px0) + "\" height=\"" + Num(py1 - py0) + "\"/></clipPath></defs>\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  svg += "<rect id=\"plot-area\" x=\"" + Num(px0) + "\" y=\"" + Num(py0) + "\" width=\"" + Num(px1 - px0) +
         "\" height=\"" + Num(py1 - py0) + "\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>\n";

  // Grid and ticks.
  svg += "<g id=\"x-ticks\" text-anchor=\"middle\">\n";
  for (const Tick& t : MakeTicks(x_axis)) {
    double x = X(t.value);
    if (t.major)
      svg += "<line x1=\"" + Num(x) + "\" y1=\"" + Num(py0) + "\" x2=\"" + Num(x) + "\" y2=\"" + Num(py1) +
             "\" stroke=\"#e3e3e3\" stroke-width=\"1\"/>\n";
    svg += "<line class=\"tick\" x1=\"" + Num(x) + "\" y1=\"" + Num(py1) + "\" x2=\"" + Num(x) + "\" y2=\"" +
           Num(py1 + (t.major ? 6 : 3.5)) + "\" stroke=\"#333333\" stroke-width=\"1\"/>\n";
    if (!t.label.empty())
      svg += "<text class=\"tick-label\" x=\"" + Num(x) + "\" y=\"" + Num(py1 + 20) + "\"" +
             (t.major ? "" : " font-size=\"11\" fill=\"#555555\"") + ">" + EscapeMarkup(t.label) + "</text>\n";
  }
  svg += "</g>\n<g id=\"y-ticks\" text-anchor=\"end\">\n";
  for (const Tick& t : MakeTicks(y_axis)) {
    double y = Y(t.value);
    if (t.major)
      svg += "<line x1=\"" + Num(px0) + "\" y1=\"" + Num(y) + "\" x2=\"" + Num(px1) + "\" y2=\"" + Num(y) +
             "\" stroke=\"#e3e3e3\" stroke-width=\"1\"/>\n";
    svg += "<line class=\"tick\" x1=\"" + Num(px0 - (t.major ? 6 : 3.5)) + "\" y1=\"" + Num(y) + "\" x2=\"" +
           Num(px0) + "\" y2=\"" + Num(y) + "\" stroke=\"#333333\" stroke-width=\"1\"/>\n";
    if (!t.label.empty())
      svg += "<text class=\"tick-label\" x=\"" + Num(px0 - 9) + "\" y=\"" + Num(y + 4.5) + "\"" +
             (t.major ? "" : " font-size=\"11\" fill=\"#555555\"") + ">" + EscapeMarkup(t.label) + "</text>\n";
  }
  svg += "</g>\n";

  // Axis titles and plot title.
  svg += "<text id=\"x-label\" x=\"" + Num((px0 + px1) / 2) + "\" y=\"" + Num(options.height - 16.0) +
         "\" text-anchor=\"middle\">" + EscapeMarkup(options.x_label) + "</text>\n";
  const double y_label_x = 22, y_label_y = (py0 + py1) / 2;
  svg += "<text id=\"y-label\" x=\"" + Num(y_label_x) + "\" y=\"" + Num(y_label_y) +
         "\" text-anchor=\"middle\" transform=\"rotate(-90 " + Num(y_label_x) + " " + Num(y_label_y) + ")\">" +
         EscapeMarkup(options.y_label) + "</text>\n";
  if (!options.title.empty())
    svg += "<text id=\"title\" x=\"" + Num(options.width / 2.0) + "\" y=\"30\" text-anchor=\"middle\" font-size=\"16\" "
           "font-weight=\"bold\">" + EscapeMarkup(options.title) + "</text>\n";

  // Guides: dashed verticals with their label beside the top end.
  for (const PlotGuide& g : options.x_guides) {
    double f = x_axis.Fraction(g.x);
    if (f < -1e-9 || f > 1 + 1e-9) continue;  // outside an explicit range
    double x = X(g.x);
    svg += "<g class=\"guide\"><line x1=\"" + Num(x) + "\" y1=\"" + Num(py0) + "\" x2=\"" + Num(x) + "\" y2=\"" +
           Num(py1) + "\" stroke=\"#666666\" stroke-width=\"1.2\" stroke-dasharray=\"6 4\"/>";
    bool room_right = x + 6 + TextWidth(g.label, 11) < px1;
    // A white halo keeps the label legible over data and grid.
    svg += "<text x=\"" + Num(room_right ? x + 5 : x - 5) + "\" y=\"" + Num(py0 + 15) +
           "\" font-size=\"11\" fill=\"#444444\" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\"" +
           (room_right ? "" : " text-anchor=\"end\"") + ">" + EscapeMarkup(g.label) + "</text></g>\n";
  }

  // Series.
  std::size_t palette_index = 0;
  std::vector<std::string> colours;
  for (const PlotSeries& s : series)
    colours.push_back(s.colour.empty() ? kPalette[palette_index++ % kPalette.size()] : s.colour);
  for (std::size_t k = 0; k < series.size(); ++k) {
    const PlotSeries& s = series[k];
    svg += "<g class=\"series\" clip-path=\"url(#plot-clip)\"><desc>" + EscapeMarkup(s.label) + "</desc>\n";
    if (s.line) {
      std::string run;
      int run_points = 0;
      auto flush = [&] {
        if (run_points >= 2)
          svg += "<polyline fill=\"none\" stroke=\"" + colours[k] +
                 "\" stroke-width=\"2\" stroke-linejoin=\"round\" points=\"" + run + "\"/>\n";
        run.clear();
        run_points = 0;
      };
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
          flush();
          continue;
        }
        if (run_points++) run += ' ';
        run += Num(X(s.x[i])) + "," + Num(Y(s.y[i]));
      }
      flush();
    }
    if (s.points)
      for (std::size_t i = 0; i < s.x.size(); ++i)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
          AppendMarker(svg, static_cast<int>(k), X(s.x[i]), Y(s.y[i]), colours[k]);
    svg += "</g>\n";
  }

  // Legend.
  if (legend_width > 0) {
    int entries = 0;
    for (const PlotSeries& s : series) entries += !s.label.empty();
    const double lx = px1 + 14, ly = py0, row = 22;
    svg += "<g id=\"legend\"><rect x=\"" + Num(lx) + "\" y=\"" + Num(ly) + "\" width=\"" + Num(legend_width) +
           "\" height=\"" + Num(entries * row + 10) + "\" fill=\"#ffffff\" stroke=\"#bbbbbb\"/>\n";
    int row_index = 0;
    for (std::size_t k = 0; k < series.size(); ++k) {
      const PlotSeries& s = series[k];
      if (s.label.empty()) continue;
      double y = ly + 16 + row * row_index++;
      if (s.line)
        svg += "<line x1=\"" + Num(lx + 8) + "\" y1=\"" + Num(y) + "\" x2=\"" + Num(lx + 34) + "\" y2=\"" + Num(y) +
               "\" stroke=\"" + colours[k] + "\" stroke-width=\"2\"/>\n";
      if (s.points) AppendMarker(svg, static_cast<int>(k), lx + 21, y, colours[k]);
      svg += "<text x=\"" + Num(lx + 42) + "\" y=\"" + Num(y + 4.5) + "\">" + EscapeMarkup(s.label) + "</text>\n";
    }
    svg += "</g>\n";
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace viaface::render
