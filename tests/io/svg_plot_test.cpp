#include "core/io/svg_plot.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/atomic_file.h"

namespace {

namespace fs = std::filesystem;
using shoal::io::FigureOptions;
using shoal::io::NiceTicks;
using shoal::io::Panel;
using shoal::io::RenderSvgFigure;
using shoal::io::Series;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::size_t CountOccurrences(const std::string& text, const std::string& needle) {
  std::size_t count = 0;
  for (std::size_t pos = text.find(needle); pos != std::string::npos;
       pos = text.find(needle, pos + needle.size())) {
    ++count;
  }
  return count;
}

struct Pixel {
  double x, y;
};

/// The points of every <polyline> in `svg`, one vector per polyline.
std::vector<std::vector<Pixel>> Polylines(const std::string& svg) {
  std::vector<std::vector<Pixel>> lines;
  const std::string marker = "<polyline points=\"";
  for (std::size_t pos = svg.find(marker); pos != std::string::npos;
       pos = svg.find(marker, pos + 1)) {
    const std::size_t begin = pos + marker.size();
    std::istringstream points(svg.substr(begin, svg.find('"', begin) - begin));
    std::vector<Pixel> line;
    std::string pair;
    while (points >> pair) {
      const std::size_t comma = pair.find(',');
      line.push_back({std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1))});
    }
    lines.push_back(line);
  }
  return lines;
}

/// Longest run of digits after a '.' in `text`.
std::size_t MaxDecimals(const std::string& text) {
  std::size_t longest = 0;
  for (std::size_t pos = text.find('.'); pos != std::string::npos; pos = text.find('.', pos + 1)) {
    std::size_t end = pos + 1;
    while (end < text.size() && std::isdigit(static_cast<unsigned char>(text[end]))) ++end;
    longest = std::max(longest, end - pos - 1);
  }
  return longest;
}

std::string Lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

Series MakeSeries(std::string label, std::vector<double> x, std::vector<double> y) {
  Series series;
  series.label = std::move(label);
  series.x = std::move(x);
  series.y = std::move(y);
  return series;
}

Panel OneSeriesPanel(std::vector<double> x, std::vector<double> y) {
  Panel panel;
  panel.series.push_back(MakeSeries("s", std::move(x), std::move(y)));
  return panel;
}

FigureOptions WithColumns(int columns) {
  FigureOptions options;
  options.columns = columns;
  return options;
}

FigureOptions WithTitle(std::string title) {
  FigureOptions options;
  options.title = std::move(title);
  return options;
}

/// A fresh folder under the system temp folder, removed again at scope exit.
struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device random;
    path = fs::temp_directory_path() /
           ("shoal_svg_plot_test_" + std::to_string(random()) + std::to_string(random()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  std::vector<std::string> Entries(const fs::path& folder) const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }
};

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("SvgPlot: axis ticks are round numbers", "[io][svg]") {
  SECTION("known ranges give the expected exact ticks") {
    CHECK(NiceTicks(0, 1, 6) == std::vector<double>{0, 0.2, 0.4, 0.6, 0.8, 1.0});
    CHECK(NiceTicks(-3.7, 12.2, 5) == std::vector<double>{-5, 0, 5, 10, 15});
    CHECK(NiceTicks(0.1, 0.3, 3) == std::vector<double>{0.1, 0.2, 0.3});
    CHECK(NiceTicks(12.2, -3.7, 5) == NiceTicks(-3.7, 12.2, 5));  // order does not matter
  }

  SECTION("ticks cover the range with a 1/2/5 x 10^k step") {
    const std::vector<std::pair<double, double>> ranges = {
        {0, 1},      {-3.7, 12.2}, {0.0013, 0.0071}, {-1e6, 3.3e6}, {99.5, 100.5},
        {-7, -6.99}, {1e-9, 3e-9}, {123456, 123457}, {-0.5, 0.5},   {0, 437}};
    for (const auto& [lo, hi] : ranges) {
      for (const int target : {2, 3, 5, 8, 12}) {
        CAPTURE(lo, hi, target);
        const std::vector<double> ticks = NiceTicks(lo, hi, target);
        REQUIRE(ticks.size() >= 2);
        CHECK(static_cast<double>(ticks.size()) <= 1.5 * (target - 1) + 3);
        CHECK(ticks.front() <= lo);
        CHECK(ticks.back() >= hi);

        const double step = ticks[1] - ticks[0];
        const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
        const bool round_step = std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 ||
                                std::abs(mantissa - 5) < 1e-6;
        CHECK(round_step);
        for (std::size_t i = 0; i < ticks.size(); ++i) {
          CHECK(ticks[i] / step == Approx(std::round(ticks[i] / step)).margin(1e-6));
          if (i > 0) CHECK(ticks[i] - ticks[i - 1] == Approx(step).epsilon(1e-6));
        }
        // Tight: dropping an end tick would no longer cover the range.
        CHECK(ticks[1] > lo);
        CHECK(ticks[ticks.size() - 2] < hi);
      }
    }
  }

  SECTION("degenerate ranges are padded") {
    const std::vector<double> around_five = NiceTicks(5, 5, 5);
    CHECK(around_five.front() < 5);
    CHECK(around_five.back() > 5);
    CHECK(NiceTicks(0, 0, 3) == std::vector<double>{-1, 0, 1});
  }

  SECTION("non-finite bounds are rejected") {
    CHECK_THROWS_AS(NiceTicks(kNaN, 1, 5), std::invalid_argument);
    CHECK_THROWS_AS(NiceTicks(0, kInf, 5), std::invalid_argument);
  }
}

TEST_CASE("SvgPlot: non-finite points break the line and are never emitted", "[io][svg]") {
  Panel panel = OneSeriesPanel({0, 1, 2, 3, 4, 5, 6}, {0, 1, kNaN, 3, 4, kInf, 6});
  panel.series.push_back(MakeSeries("", {0, -kInf, 2}, {1, 1, 1}));
  const std::string svg = RenderSvgFigure({panel});

  const auto lines = Polylines(svg);
  REQUIRE(lines.size() == 2);  // {0,1} and {3,4}; lone points become dots
  CHECK(lines[0].size() == 2);
  CHECK(lines[1].size() == 2);
  // 6 is a lone piece, as are both finite points of the second series.
  CHECK(CountOccurrences(svg, "<circle") == 3);
  const std::string lower = Lowercase(svg);
  CHECK(lower.find("nan") == std::string::npos);
  CHECK(lower.find("inf") == std::string::npos);
}

TEST_CASE("SvgPlot: text is XML-escaped", "[io][svg]") {
  Panel panel = OneSeriesPanel({0, 1}, {0, 1});
  panel.title = "a<b & c>d";
  panel.x_label = "\"quoted\" 'x'";
  panel.y_label = "bell\x07";
  panel.series[0].label = "<&>";
  panel.series[0].color = "red\" onload=\"alert(1)";
  const std::string svg = RenderSvgFigure({panel}, WithTitle("T&T"));

  CHECK(svg.find("a&lt;b &amp; c&gt;d") != std::string::npos);
  CHECK(svg.find("&quot;quoted&quot; &apos;x&apos;") != std::string::npos);
  CHECK(svg.find("&lt;&amp;&gt;") != std::string::npos);
  CHECK(svg.find("T&amp;T") != std::string::npos);
  CHECK(svg.find("<&>") == std::string::npos);
  CHECK(svg.find("a<b") == std::string::npos);
  CHECK(svg.find("onload=\"") == std::string::npos);
  CHECK(svg.find('\x07') == std::string::npos);
  // Every '&' starts an entity.
  for (std::size_t pos = svg.find('&'); pos != std::string::npos; pos = svg.find('&', pos + 1)) {
    const std::string rest = svg.substr(pos, 6);
    CAPTURE(rest);
    CHECK((rest.rfind("&amp;", 0) == 0 || rest.rfind("&lt;", 0) == 0 ||
           rest.rfind("&gt;", 0) == 0 || rest.rfind("&quot;", 0) == 0 ||
           rest.rfind("&apos;", 0) == 0));
  }
}

TEST_CASE("SvgPlot: mismatched x and y lengths throw", "[io][svg]") {
  Panel panel = OneSeriesPanel({0, 1, 2}, {0, 1});
  panel.series[0].label = "velocity";
  CHECK_THROWS_AS(RenderSvgFigure({panel}), std::invalid_argument);
  CHECK_THROWS_WITH(RenderSvgFigure({panel}), Catch::Contains("velocity"));

  TempDir dir;
  const fs::path path = dir.path / "never.svg";
  CHECK_THROWS_AS(shoal::io::WriteSvgFigure(path.string(), {panel}), std::invalid_argument);
  CHECK_FALSE(fs::exists(path));
}

TEST_CASE("SvgPlot: invalid figure options throw", "[io][svg]") {
  const Panel panel = OneSeriesPanel({0, 1}, {0, 1});
  CHECK_THROWS_AS(RenderSvgFigure({panel}, WithColumns(0)), std::invalid_argument);
  FigureOptions narrow;
  narrow.panel_width = 10;
  CHECK_THROWS_AS(RenderSvgFigure({panel}, narrow), std::invalid_argument);
  FigureOptions nan_height;
  nan_height.panel_height = kNaN;
  CHECK_THROWS_AS(RenderSvgFigure({panel}, nan_height), std::invalid_argument);
}

TEST_CASE("SvgPlot: equal_aspect gives equal scale on both axes", "[io][svg]") {
  // An L: 10 units right, then 10 units up.
  Panel panel = OneSeriesPanel({0, 10, 10}, {0, 0, 10});
  const auto pixels_per_unit = [](const Panel& p) {
    const auto lines = Polylines(RenderSvgFigure({p}));
    REQUIRE(lines.size() == 1);
    REQUIRE(lines[0].size() == 3);
    const auto& l = lines[0];
    return std::pair{std::abs(l[1].x - l[0].x) / 10, std::abs(l[2].y - l[1].y) / 10};
  };

  const auto [free_h, free_v] = pixels_per_unit(panel);
  CHECK(std::abs(free_h - free_v) > 1);  // the default panel is wider than tall

  panel.equal_aspect = true;
  const auto [h, v] = pixels_per_unit(panel);
  CHECK(h == Approx(v).epsilon(0.002));

  panel.swap_xy = true;
  const auto [swapped_h, swapped_v] = pixels_per_unit(panel);
  CHECK(swapped_h == Approx(swapped_v).epsilon(0.002));
}

TEST_CASE("SvgPlot: swap_xy puts y right and x up", "[io][svg]") {
  // North (x) grows, East (y) constant: a line pointing up the page.
  Panel panel = OneSeriesPanel({0, 10}, {5, 5});
  panel.swap_xy = true;
  const auto lines = Polylines(RenderSvgFigure({panel}));
  REQUIRE(lines.size() == 1);
  REQUIRE(lines[0].size() == 2);
  CHECK(lines[0][0].x == Approx(lines[0][1].x));
  CHECK(lines[0][1].y < lines[0][0].y - 50);  // SVG y grows downwards
}

TEST_CASE("SvgPlot: constant and empty series still render", "[io][svg]") {
  Panel constant = OneSeriesPanel({0, 1, 2, 3}, {3, 3, 3, 3});
  Panel empty;
  empty.series.push_back(MakeSeries("nothing", {}, {}));
  Panel all_nan = OneSeriesPanel({kNaN, kNaN}, {1, 2});
  const std::string svg = RenderSvgFigure({constant, empty, all_nan, Panel{}}, WithColumns(2));

  CHECK(svg.rfind("</svg>\n") == svg.size() - 7);
  CHECK(Polylines(svg).size() == 1);
  CHECK(svg.find(">3.0</text>") != std::string::npos);  // y ticks around the constant
  CHECK(svg.find(">nothing</text>") != std::string::npos);
  CHECK(Lowercase(svg).find("nan") == std::string::npos);
  CHECK(svg.find("width=\"1040\" height=\"600\"") != std::string::npos);  // 2 x 2 grid
}

TEST_CASE("SvgPlot: figure has axes, labels, legend and title", "[io][svg]") {
  Panel panel = OneSeriesPanel({0, 1, 2}, {0, 4, 1});
  panel.title = "Panel title";
  panel.x_label = "time [s]";
  panel.y_label = "height [m]";
  panel.series[0].label = "truth";
  panel.series.push_back(MakeSeries("", {0, 2}, {1, 2}));
  panel.series.back().dashed = true;
  panel.series.push_back(MakeSeries("start", {0}, {0}));
  panel.series.back().markers = true;
  const std::string svg = RenderSvgFigure({panel}, WithTitle("Figure title"));

  for (const char* text : {">Panel title<", ">time [s]<", ">height [m]<", ">truth<", ">start<",
                           ">Figure title<", ">0<", ">4<"}) {
    CAPTURE(text);
    CHECK(svg.find(text) != std::string::npos);
  }
  CHECK(svg.find("rotate(-90") != std::string::npos);  // y label
  CHECK(svg.find("stroke-dasharray") != std::string::npos);
  // Colours come from the palette in order.
  CHECK(svg.find("stroke=\"#0072B2\"") != std::string::npos);
  CHECK(svg.find("stroke=\"#D55E00\"") != std::string::npos);
  CHECK(svg.find("fill=\"#009E73\"") != std::string::npos);
  // Two legend entries: one line sample (truth) and one marker (start); unlabelled omitted.
  CHECK(CountOccurrences(svg, "fill-opacity=\"0.85\"") == 1);
}

TEST_CASE("SvgPlot: where every corner holds data, the legend gets headroom above it",
          "[io][svg]") {
  // A zig-zag over the whole range: each corner of the plot area has data in it.
  std::vector<double> x, y;
  for (int i = 0; i <= 40; ++i) {
    x.push_back(i);
    y.push_back(i % 2 == 0 ? 0.0 : 10.0);
  }
  Panel panel = OneSeriesPanel(x, y);
  panel.series[0].label = "zig-zag";
  panel.series.push_back(MakeSeries("second", {0, 40}, {5, 5}));
  const std::string svg = RenderSvgFigure({panel});
  const std::size_t rect = svg.find("fill-opacity=\"0.85\"");
  REQUIRE(rect != std::string::npos);
  const std::size_t open = svg.rfind("<rect", rect);
  const auto attribute = [&](const std::string& name) {
    const std::size_t at = svg.find(name + "=\"", open) + name.size() + 2;
    return std::stod(svg.substr(at, svg.find('"', at) - at));
  };
  const double left = attribute("x"), top = attribute("y"), width = attribute("width"),
               height = attribute("height");
  // No point of the data's lines falls inside the legend's box.
  for (const std::vector<Pixel>& line : Polylines(svg)) {
    for (const Pixel& p : line) {
      CAPTURE(p.x, p.y, left, top, width, height);
      REQUIRE_FALSE((p.x > left && p.x < left + width && p.y > top && p.y < top + height));
    }
  }
  // The axis grew above the data: a tick label above 10.
  CHECK((svg.find(">12<") != std::string::npos || svg.find(">14<") != std::string::npos ||
         svg.find(">15<") != std::string::npos || svg.find(">16<") != std::string::npos));
}

TEST_CASE("SvgPlot: output is deterministic and compact", "[io][svg]") {
  std::vector<double> x, y;
  for (int i = 0; i < 100000; ++i) {
    x.push_back(i * 1e-3);
    y.push_back(std::sin(i * 1e-3) / 3.0);
  }
  Panel panel = OneSeriesPanel(x, y);
  const std::string svg = RenderSvgFigure({panel});
  CHECK(svg == RenderSvgFigure({panel}));
  CHECK(svg.size() < 60000);  // dense points are decimated
  const auto lines = Polylines(svg);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].size() > 100);
  // Pixel coordinates carry at most two decimals.
  CHECK(MaxDecimals(svg) == 2);
}

TEST_CASE("WriteFileAtomically: writes content and leaves no temp files", "[io][svg][atomic]") {
  TempDir dir;
  const fs::path folder = dir.path / "a" / "b";
  const fs::path path = folder / "out.txt";

  shoal::io::WriteFileAtomically(path.string(), std::string("first\0binary", 12));
  CHECK(ReadFile(path) == std::string("first\0binary", 12));
  shoal::io::WriteFileAtomically(path.string(), "second");
  CHECK(ReadFile(path) == "second");
  CHECK(dir.Entries(folder) == std::vector<std::string>{"out.txt"});

  shoal::io::WriteSvgFigure((folder / "fig.svg").string(), {OneSeriesPanel({0, 1}, {1, 0})});
  CHECK(ReadFile(folder / "fig.svg").find("<svg") != std::string::npos);
  CHECK(dir.Entries(folder) == std::vector<std::string>{"fig.svg", "out.txt"});
}

TEST_CASE("WriteFileAtomically: throws naming the path when it cannot write", "[io][svg][atomic]") {
  TempDir dir;
  const fs::path regular_file = dir.path / "file";
  shoal::io::WriteFileAtomically(regular_file.string(), "x");

  SECTION("parent is a regular file") {
    const std::string path = (regular_file / "sub" / "out.svg").string();
    CHECK_THROWS_AS(shoal::io::WriteFileAtomically(path, "data"), shoal::io::FileError);
    CHECK_THROWS_WITH(shoal::io::WriteFileAtomically(path, "data"), Catch::Contains(path));
  }

  SECTION("target is a non-empty directory: the temp file is cleaned up") {
    const fs::path target = dir.path / "target";
    fs::create_directories(target / "inside");
    CHECK_THROWS_WITH(shoal::io::WriteFileAtomically(target.string(), "data"),
                      Catch::Contains(target.string()));
    CHECK(dir.Entries(dir.path) == std::vector<std::string>{"file", "target"});
  }

  CHECK(ReadFile(regular_file) == "x");
}
