#include "viaface/render/svg_plot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace viaface::render {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// A tiny XML checker, enough for the SVG we write: balanced tags, quoted attributes, no
// duplicate attributes, text without a raw '<' and with only the five predefined entities
// or numeric references. Collects every element with its attributes and direct text.
struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;
  std::string parent;
  std::map<std::string, std::string> parent_attributes;
};

PlotSeries Series(std::string label, std::vector<double> x, std::vector<double> y, std::string colour = "") {
  PlotSeries series;
  series.label = std::move(label);
  series.x = std::move(x);
  series.y = std::move(y);
  series.colour = std::move(colour);
  return series;
}

bool IsNameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == '.'; }

bool CheckEntities(const std::string& s, std::string& why) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<') return why = "raw '<' in text", false;
    if (s[i] != '&') continue;
    std::size_t end = s.find(';', i);
    if (end == std::string::npos) return why = "unterminated entity", false;
    std::string entity = s.substr(i + 1, end - i - 1);
    if (entity != "amp" && entity != "lt" && entity != "gt" && entity != "quot" && entity != "apos" &&
        !(entity.size() > 1 && entity[0] == '#'))
      return why = "unknown entity &" + entity + ";", false;
  }
  return true;
}

bool ParseXml(const std::string& xml, std::vector<Element>& elements, std::string& why) {
  std::vector<std::size_t> stack;  // indices into elements
  std::size_t i = 0;
  int roots = 0;
  while (i < xml.size()) {
    if (xml[i] != '<') {
      std::size_t next = xml.find('<', i);
      std::string text = xml.substr(i, next == std::string::npos ? std::string::npos : next - i);
      if (!CheckEntities(text, why)) return false;
      bool blank = text.find_first_not_of(" \n\t\r") == std::string::npos;
      if (stack.empty() && !blank) return why = "text outside the root", false;
      if (!stack.empty()) elements[stack.back()].text += text;
      if (next == std::string::npos) break;
      i = next;
      continue;
    }
    if (xml.compare(i, 5, "<?xml") == 0) {
      if (i != 0) return why = "XML declaration not at the start", false;
      std::size_t end = xml.find("?>", i);
      if (end == std::string::npos) return why = "unterminated declaration", false;
      i = end + 2;
      continue;
    }
    if (xml.compare(i, 4, "<!--") == 0) {
      std::size_t end = xml.find("-->", i);
      if (end == std::string::npos) return why = "unterminated comment", false;
      i = end + 3;
      continue;
    }
    bool closing = xml.compare(i, 2, "</") == 0;
    std::size_t j = i + (closing ? 2 : 1);
    std::size_t name_start = j;
    while (j < xml.size() && IsNameChar(xml[j])) ++j;
    std::string name = xml.substr(name_start, j - name_start);
    if (name.empty()) return why = "empty tag name at " + std::to_string(i), false;
    if (closing) {
      while (j < xml.size() && std::isspace(static_cast<unsigned char>(xml[j]))) ++j;
      if (j >= xml.size() || xml[j] != '>') return why = "bad closing tag " + name, false;
      if (stack.empty() || elements[stack.back()].name != name) return why = "unbalanced </" + name + ">", false;
      stack.pop_back();
      i = j + 1;
      continue;
    }
    Element element;
    element.name = name;
    element.parent = stack.empty() ? "" : elements[stack.back()].name;
    if (!stack.empty()) element.parent_attributes = elements[stack.back()].attributes;
    bool self_closing = false;
    for (;;) {
      while (j < xml.size() && std::isspace(static_cast<unsigned char>(xml[j]))) ++j;
      if (j >= xml.size()) return why = "unterminated tag " + name, false;
      if (xml[j] == '>') { ++j; break; }
      if (xml.compare(j, 2, "/>") == 0) { self_closing = true; j += 2; break; }
      std::size_t attr_start = j;
      while (j < xml.size() && IsNameChar(xml[j])) ++j;
      std::string attr = xml.substr(attr_start, j - attr_start);
      if (attr.empty() || j >= xml.size() || xml[j] != '=') return why = "bad attribute in " + name, false;
      ++j;
      if (j >= xml.size() || xml[j] != '"') return why = "unquoted attribute " + attr, false;
      std::size_t end = xml.find('"', j + 1);
      if (end == std::string::npos) return why = "unterminated attribute " + attr, false;
      std::string value = xml.substr(j + 1, end - j - 1);
      if (!CheckEntities(value, why)) return false;
      if (element.attributes.count(attr)) return why = "duplicate attribute " + attr, false;
      element.attributes[attr] = value;
      j = end + 1;
    }
    if (stack.empty()) ++roots;
    elements.push_back(element);
    if (!self_closing) stack.push_back(elements.size() - 1);
    i = j;
  }
  if (!stack.empty()) return why = "unclosed <" + elements[stack.back()].name + ">", false;
  if (roots != 1) return why = "expected one root element, found " + std::to_string(roots), false;
  return true;
}

std::vector<Element> ParseOrFail(const std::string& svg) {
  std::vector<Element> elements;
  std::string why;
  EXPECT_TRUE(ParseXml(svg, elements, why)) << why;
  return elements;
}

struct Rect {
  double x, y, w, h;
};

Rect PlotArea(const std::vector<Element>& elements) {
  for (const Element& e : elements)
    if (e.name == "rect" && e.attributes.count("id") && e.attributes.at("id") == "plot-area")
      return {std::stod(e.attributes.at("x")), std::stod(e.attributes.at("y")), std::stod(e.attributes.at("width")),
              std::stod(e.attributes.at("height"))};
  ADD_FAILURE() << "no plot-area rect";
  return {0, 0, 1, 1};
}

std::vector<std::vector<std::pair<double, double>>> Polylines(const std::vector<Element>& elements) {
  std::vector<std::vector<std::pair<double, double>>> lines;
  for (const Element& e : elements) {
    if (e.name != "polyline") continue;
    std::vector<std::pair<double, double>> points;
    std::istringstream in(e.attributes.at("points"));
    std::string pair;
    while (in >> pair) {
      std::size_t comma = pair.find(',');
      points.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
    }
    lines.push_back(points);
  }
  return lines;
}

TEST(SvgPlotTest, DocumentIsWellFormedXmlWithTitleAxesAndLegend) {
  PlotSeries a = Series("via points", {50, 80, 120}, {1.5, 1.0, 0.5});
  PlotSeries b = Series("raw floats", {104000}, {0.0001});
  PlotOptions options;
  options.title = "Rate–distortion";
  options.x_label = "bit rate (bits per second)";
  options.y_label = "RMS error (mm)";
  options.log_x = options.log_y = true;
  options.x_guides = {{100, "100 bps (the paper)"}};
  std::string svg = RenderSvgPlot({a, b}, options);
  auto elements = ParseOrFail(svg);
  ASSERT_FALSE(elements.empty());
  EXPECT_EQ(elements[0].name, "svg");
  EXPECT_EQ(elements[0].attributes.at("width"), "820");
  std::map<std::string, std::string> texts_by_id;
  int legend_texts = 0;
  for (const Element& e : elements) {
    if (e.attributes.count("id")) texts_by_id[e.attributes.at("id")] = e.text;
    if (e.name == "text" && e.parent == "g" && (e.text == "via points" || e.text == "raw floats")) ++legend_texts;
  }
  EXPECT_EQ(texts_by_id["title"], "Rate–distortion");
  EXPECT_EQ(texts_by_id["x-label"], "bit rate (bits per second)");
  EXPECT_EQ(texts_by_id["y-label"], "RMS error (mm)");
  EXPECT_EQ(legend_texts, 2);
  EXPECT_NE(svg.find("100 bps (the paper)"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);  // the guide
}

TEST(SvgPlotTest, KnownPointLandsAtExpectedPixelOnLinearAxes) {
  PlotOptions options;
  options.x_min = 0;
  options.x_max = 10;
  options.y_min = 0;
  options.y_max = 100;
  std::string svg = RenderSvgPlot({Series("s", {2, 8}, {25, 75})}, options);
  auto elements = ParseOrFail(svg);
  Rect area = PlotArea(elements);
  auto lines = Polylines(elements);
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0].size(), 2u);
  EXPECT_NEAR(lines[0][0].first, area.x + 0.2 * area.w, 0.01);
  EXPECT_NEAR(lines[0][0].second, area.y + area.h - 0.25 * area.h, 0.01);
  EXPECT_NEAR(lines[0][1].first, area.x + 0.8 * area.w, 0.01);
  EXPECT_NEAR(lines[0][1].second, area.y + area.h - 0.75 * area.h, 0.01);
  // Markers sit on the same pixels.
  int circles = 0;
  for (Element e : elements)
    if (e.name == "circle" && e.parent_attributes["class"] == "series") {
      ++circles;
      EXPECT_NEAR(std::stod(e.attributes.at("cx")), circles == 1 ? lines[0][0].first : lines[0][1].first, 0.01);
    }
  EXPECT_EQ(circles, 2);
}

TEST(SvgPlotTest, LogAxisSpansWholeDecadesWithTwoFiveSubticks) {
  PlotOptions options;
  options.log_x = true;
  // 30 … 3000 → automatic range 10 … 10 000; 100 sits one third of the way.
  std::string svg = RenderSvgPlot({Series("s", {30, 100, 3000}, {1, 2, 3})}, options);
  auto elements = ParseOrFail(svg);
  Rect area = PlotArea(elements);
  auto lines = Polylines(elements);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NEAR(lines[0][1].first, area.x + area.w / 3.0, 0.01);
  EXPECT_NEAR(lines[0][0].first, area.x + area.w * (std::log10(3.0)) / 3.0, 0.01);

  std::vector<double> tick_x;
  std::vector<std::string> labels;
  for (const Element& e : elements) {
    if (e.parent != "g") continue;
    if (e.name == "line" && e.attributes.count("class") && e.attributes.at("x1") == e.attributes.at("x2") &&
        std::stod(e.attributes.at("y1")) == area.y + area.h)
      tick_x.push_back(std::stod(e.attributes.at("x1")));
    if (e.name == "text" && e.attributes.count("class")) labels.push_back(e.text);
  }
  // Decades 10, 100, 1000, 10 000 and subticks 20, 50, 200, 500, 2000, 5000.
  std::vector<double> expected;
  for (double v : {10., 20., 50., 100., 200., 500., 1000., 2000., 5000., 10000.})
    expected.push_back(area.x + area.w * (std::log10(v) - 1) / 3.0);
  ASSERT_EQ(tick_x.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_NEAR(tick_x[i], expected[i], 0.01) << i;
  for (const char* label : {"10", "100", "1000", "10000"})
    EXPECT_NE(std::find(labels.begin(), labels.end(), label), labels.end()) << label;
  // Four decades are enough to read the axis by: the subticks carry no label.
  EXPECT_EQ(std::find(labels.begin(), labels.end(), "20"), labels.end());
}

TEST(SvgPlotTest, LargeDecadesAreLabelledAsPowersOfTen) {
  PlotOptions options;
  options.log_x = true;
  std::string svg = RenderSvgPlot({Series("s", {50, 200000}, {1, 2})}, options);
  ParseOrFail(svg);
  EXPECT_NE(svg.find(">10⁵<"), std::string::npos);
  EXPECT_NE(svg.find(">10⁶<"), std::string::npos);
  EXPECT_NE(svg.find(">1000<"), std::string::npos);
}

TEST(SvgPlotTest, TextIsEscaped) {
  PlotOptions options;
  options.title = "a & b <c> \"d\"";
  options.x_label = "x < 1";
  std::string svg = RenderSvgPlot({Series("<script>&", {1, 2}, {1, 2})}, options);
  auto elements = ParseOrFail(svg);
  EXPECT_NE(svg.find("a &amp; b &lt;c&gt; &quot;d&quot;"), std::string::npos);
  EXPECT_NE(svg.find("&lt;script&gt;&amp;"), std::string::npos);
  EXPECT_EQ(svg.find("<script>"), std::string::npos);
  bool found = false;
  for (const Element& e : elements) found |= e.name == "text" && e.text == "x &lt; 1";
  EXPECT_TRUE(found);
}

TEST(SvgPlotTest, NonFinitePointsBreakTheLine) {
  std::string svg = RenderSvgPlot({Series("s", {1, 2, kNaN, 4, 5}, {1, 2, 3, 4, std::numeric_limits<double>::infinity()})}, {});
  auto lines = Polylines(ParseOrFail(svg));
  // (1,1)-(2,2), then (4,4) alone (no polyline of one point), (5,inf) skipped.
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].size(), 2u);
}

TEST(SvgPlotTest, SeriesWithoutColourTakeDistinctPaletteColours) {
  PlotSeries a = Series("a", {1, 2}, {1, 2}), b = Series("b", {1, 2}, {2, 1}), c = Series("c", {1, 2}, {3, 3}, "#123abc");
  auto elements = ParseOrFail(RenderSvgPlot({a, b, c}, {}));
  std::vector<std::string> strokes;
  for (const Element& e : elements)
    if (e.name == "polyline") strokes.push_back(e.attributes.at("stroke"));
  ASSERT_EQ(strokes.size(), 3u);
  EXPECT_EQ(strokes[0], "#0072B2");  // Okabe–Ito blue
  EXPECT_EQ(strokes[1], "#D55E00");  // vermillion
  EXPECT_EQ(strokes[2], "#123abc");
}

TEST(SvgPlotTest, LinearTicksAreRoundNumbersCoveringTheData) {
  auto elements = ParseOrFail(RenderSvgPlot({Series("s", {0.13, 0.87}, {3, 47})}, {}));
  std::vector<std::string> labels;
  for (const Element& e : elements)
    if (e.name == "text" && e.attributes.count("class")) labels.push_back(e.text);
  for (const char* label : {"0.1", "0.5", "0.9", "0", "10", "50"})
    EXPECT_NE(std::find(labels.begin(), labels.end(), label), labels.end()) << label;
}

TEST(SvgPlotTest, InvalidInputThrows) {
  PlotOptions log_x;
  log_x.log_x = true;
  EXPECT_THROW(RenderSvgPlot({}, {}), std::invalid_argument);
  EXPECT_THROW(RenderSvgPlot({Series("s", {kNaN}, {1})}, {}), std::invalid_argument);
  EXPECT_THROW(RenderSvgPlot({Series("s", {0, 1}, {1, 2})}, log_x), std::invalid_argument);
  EXPECT_THROW(RenderSvgPlot({Series("s", {1, 2}, {1})}, {}), std::invalid_argument);
  EXPECT_THROW(RenderSvgPlot({Series("s", {1, 2}, {1, 2}, "red\" onload=\"x")}, {}), std::invalid_argument);
  PlotOptions tiny;
  tiny.width = 10;
  EXPECT_THROW(RenderSvgPlot({Series("s", {1, 2}, {1, 2})}, tiny), std::invalid_argument);
  PlotOptions reversed;
  reversed.x_min = 5;
  reversed.x_max = 1;
  EXPECT_THROW(RenderSvgPlot({Series("s", {1, 2}, {1, 2})}, reversed), std::invalid_argument);
  PlotOptions bad_guide = log_x;
  bad_guide.x_guides = {{-1, "negative"}};
  EXPECT_THROW(RenderSvgPlot({Series("s", {1, 2}, {1, 2})}, bad_guide), std::invalid_argument);
}

}  // namespace
}  // namespace viaface::render
