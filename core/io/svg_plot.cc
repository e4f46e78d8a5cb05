#include "core/io/svg_plot.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>

#include "core/io/atomic_file.h"

namespace shoal::io {
namespace {

// ---------------------------------------------------------------------------------------
// Layout and style constants (pixels unless noted).

constexpr double kFigureTitleHeight = 34;
constexpr double kMarginLeft = 66;  // y label + y tick labels
constexpr double kMarginRight = 16;
constexpr double kMarginTop = 30;     // panel title
constexpr double kMarginBottom = 46;  // x tick labels + x label
constexpr double kMinPlotSize = 20;   // smallest plot area options may leave
constexpr double kPixelsPerXTick = 90;
constexpr double kPixelsPerYTick = 55;
constexpr double kLineWidth = 1.6;
constexpr double kMarkerRadius = 3;
constexpr double kLineTolerance = 0.25;  // thinning moves a line by at most twice this
constexpr double kLegendInset = 8;
constexpr double kLegendPadding = 6;
constexpr double kLegendRowHeight = 16;
constexpr double kLegendSampleLength = 22;
constexpr double kApproxCharWidth = 6.2;  // at the 11 px default font size
constexpr double kTextBaselineShift = 4;  // centres 11 px text vertically on a point

constexpr std::string_view kGridColor = "#e3e3e3";
constexpr std::string_view kFrameColor = "#444444";

/// Okabe-Ito colour-blind-safe palette; yellow last as it is faint on white.
constexpr std::array<std::string_view, 8> kPalette = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                      "#E69F00", "#56B4E9", "#000000", "#F0E442"};

// ---------------------------------------------------------------------------------------
// Text and number formatting.

std::string ToChars(double value, std::chars_format format, int precision) {
  char buffer[400];  // enough for any double in fixed format with a few decimals
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value, format, precision);
  if (result.ec != std::errc()) return "0";  // unreachable for the precisions used here
  return std::string(buffer, result.ptr);
}

/// Pixel coordinate: at most 2 decimals, trailing zeros dropped, locale independent.
std::string Num(double value) {
  std::string text = ToChars(value, std::chars_format::fixed, 2);
  if (text.find('.') != std::string::npos) {
    text.erase(text.find_last_not_of('0') + 1);
    if (text.back() == '.') text.pop_back();
  }
  return text == "-0" ? "0" : text;
}

/// Escapes XML special characters; control characters that XML 1.0 forbids become spaces.
std::string Escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        const bool forbidden =
            static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r';
        out += forbidden ? ' ' : c;
    }
  }
  return out;
}

/// Number of code points in UTF-8 text (an estimate of its rendered width).
std::size_t CountChars(std::string_view text) {
  return static_cast<std::size_t>(std::count_if(text.begin(), text.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  }));
}

// ---------------------------------------------------------------------------------------
// Ticks.

/// 10^exponent; exact (repeated exact products) for |exponent| <= 22.
double Pow10(int exponent) {
  if (exponent < 0 || exponent > 22) return std::pow(10.0, exponent);
  double result = 1;
  for (int i = 0; i < exponent; ++i) result *= 10;
  return result;
}

/// The double nearest to integer * 10^exponent (dividing by an exact power of ten rounds
/// once, so 3 * 10^-1 gives exactly the literal 0.3).
double ScaledDecimal(double integer, int exponent) {
  if (exponent >= 0) return integer * Pow10(exponent);
  if (exponent >= -300) return integer / Pow10(-exponent);
  return integer * std::pow(10.0, exponent);
}

constexpr int kMaxTickCount = 1000;
constexpr double kSmallestSpan = 1e-280;  // narrower ranges count as a single value

/// Tick values and the decimal exponent of their step (for formatting labels).
struct TickSet {
  std::vector<double> values;
  int exponent = 0;
};

TickSet ComputeTicks(double lo, double hi, int target_count) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    throw std::invalid_argument("NiceTicks: range bounds must be finite");
  }
  if (lo > hi) std::swap(lo, hi);
  target_count = std::clamp(target_count, 2, kMaxTickCount);

  const double magnitude = std::max(std::abs(lo), std::abs(hi));
  if (hi - lo <= magnitude * 1e-12 || hi - lo < kSmallestSpan) {  // pad around the middle
    const double middle = lo / 2 + hi / 2;
    const double pad = std::abs(middle) * 0.1 >= kSmallestSpan ? std::abs(middle) * 0.1 : 1.0;
    lo = middle - pad;
    hi = middle + pad;
  }
  // Fallback when round ticks would overflow: just the ends.
  // (magnitude 0, a range [0, 0]: exponent 0, never the int cast of log10(0) = -inf.)
  TickSet ends{{lo, hi}, magnitude > 0.0 ? static_cast<int>(std::floor(std::log10(magnitude))) : 0};
  const double span = hi - lo;
  if (!std::isfinite(span)) return ends;

  // step = mantissa * 10^exponent with mantissa in {1, 2, 5}, rounded from the step that
  // would give exactly target_count ticks (thresholds as in Heckbert, Graphics Gems 1990).
  const double raw_step = span / (target_count - 1);
  int exponent = static_cast<int>(std::floor(std::log10(raw_step)));
  const double fraction = raw_step / ScaledDecimal(1, exponent);
  double mantissa = fraction < 1.5 ? 1 : fraction < 3 ? 2 : fraction < 7 ? 5 : 10;
  if (mantissa == 10) {
    mantissa = 1;
    ++exponent;
  }
  const auto tick = [&](double k) { return ScaledDecimal(k * mantissa, exponent); };
  const double step = tick(1);

  // Tightest covering ticks; the nudges repair rounding in the divisions.
  double first = std::floor(lo / step);
  double last = std::ceil(hi / step);
  for (int i = 0; i < 4 && tick(first) > lo; ++i) first -= 1;
  for (int i = 0; i < 4 && tick(first + 1) <= lo; ++i) first += 1;
  for (int i = 0; i < 4 && tick(last) < hi; ++i) last += 1;
  for (int i = 0; i < 4 && tick(last - 1) >= hi; ++i) last -= 1;
  if (!std::isfinite(tick(first)) || !std::isfinite(tick(last))) return ends;

  TickSet ticks{{}, exponent};
  for (double k = first; k <= last; k += 1) {
    const double value = tick(k);
    ticks.values.push_back(value == 0 ? 0.0 : value);  // no "-0"
  }
  return ticks;
}

/// Tick label with as many decimals as the step needs.
std::string FormatTick(double value, int step_exponent, double max_abs_tick) {
  const int decimals = std::max(0, -step_exponent);
  if (decimals <= 6 && max_abs_tick < 1e9) {
    return ToChars(value, std::chars_format::fixed, decimals);
  }
  const int digits = static_cast<int>(std::floor(std::log10(max_abs_tick))) - step_exponent + 1;
  return ToChars(value, std::chars_format::general, std::clamp(digits, 1, 17));
}

// ---------------------------------------------------------------------------------------
// Geometry.

struct Point {
  double x = 0, y = 0;
};

bool IsFinite(Point p) { return std::isfinite(p.x) && std::isfinite(p.y); }

/// Running min/max of finite values.
struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double value) {
    lo = std::min(lo, value);
    hi = std::max(hi, value);
  }
  bool Empty() const { return lo > hi; }
};

/// One screen axis: the data interval it shows and the ticks inside it.
struct Axis {
  double lo = 0, hi = 1;
  std::vector<double> ticks;
  int step_exponent = 0;

  std::string Label(double tick) const {
    double max_abs = 0;
    for (const double t : ticks) max_abs = std::max(max_abs, std::abs(t));
    return FormatTick(tick, step_exponent, max_abs);
  }
};

int TargetTickCount(double pixels, double pixels_per_tick) {
  return std::max(2, static_cast<int>(pixels / pixels_per_tick) + 1);
}

/// Axis whose ends are the round ticks covering `data` (or [0, 1] if it is empty).
Axis CoveringAxis(const Range& data, double pixels, double pixels_per_tick) {
  const int target = TargetTickCount(pixels, pixels_per_tick);
  TickSet ticks =
      data.Empty() ? ComputeTicks(0, 1, target) : ComputeTicks(data.lo, data.hi, target);
  return {ticks.values.front(), ticks.values.back(), std::move(ticks.values), ticks.exponent};
}

/// Widens `axis` about its centre (or, with `from_low`, upwards from its low end) to `span`,
/// keeping the round ticks that fall inside.
void Widen(Axis& axis, double span, double pixels, double pixels_per_tick, bool from_low = false) {
  const double middle = axis.lo / 2 + axis.hi / 2;
  const double lo = from_low ? axis.lo : middle - span / 2;
  const double hi = from_low ? axis.lo + span : middle + span / 2;
  if (!std::isfinite(lo) || !std::isfinite(hi)) return;
  TickSet ticks = ComputeTicks(lo, hi, TargetTickCount(pixels, pixels_per_tick));
  std::erase_if(ticks.values, [&](double t) { return t < lo || t > hi; });
  axis = {lo, hi, std::move(ticks.values), ticks.exponent};
}

/// A series' coordinates in screen orientation (horizontal, vertical).
struct Oriented {
  const std::vector<double>& h;
  const std::vector<double>& v;
};

Oriented Orient(const Series& series, bool swap_xy) {
  return swap_xy ? Oriented{series.ys(), series.xs()} : Oriented{series.xs(), series.ys()};
}

/// A panel's plot area in pixels and the data window it shows.
struct Frame {
  double left = 0, top = 0, width = 0, height = 0;
  Axis h, v;

  /// Pixel position of a data point (halving first so that no difference overflows).
  Point Map(double hv, double vv) const {
    return {left + (hv / 2 - h.lo / 2) / (h.hi / 2 - h.lo / 2) * width,
            top + height - (vv / 2 - v.lo / 2) / (v.hi / 2 - v.lo / 2) * height};
  }
};

/// `headroom` pixels at the top of the plot area are left free of data (for the legend).
Frame MakeFrame(const Panel& panel, Point origin, const FigureOptions& options,
                double headroom = 0.0) {
  Frame frame;
  frame.left = origin.x + kMarginLeft;
  frame.top = origin.y + kMarginTop;
  frame.width = options.panel_width - kMarginLeft - kMarginRight;
  frame.height = options.panel_height - kMarginTop - kMarginBottom;

  Range h_data, v_data;
  for (const Series& series : panel.series) {
    const Oriented data = Orient(series, panel.swap_xy);
    for (std::size_t i = 0; i < data.h.size(); ++i) {
      if (std::isfinite(data.h[i]) && std::isfinite(data.v[i])) {
        h_data.Add(data.h[i]);
        v_data.Add(data.v[i]);
      }
    }
  }
  if (headroom > 0.0 && !panel.equal_aspect && v_data.hi > v_data.lo) {
    v_data.Add(v_data.hi + (v_data.hi - v_data.lo) * headroom / (frame.height - headroom));
  }
  frame.h = CoveringAxis(h_data, frame.width, kPixelsPerXTick);
  frame.v = CoveringAxis(v_data, frame.height, kPixelsPerYTick);

  if (panel.equal_aspect) {
    const double h_scale = frame.width / (frame.h.hi - frame.h.lo);  // pixels per unit
    const double v_scale = frame.height / (frame.v.hi - frame.v.lo);
    if (h_scale > v_scale) {
      Widen(frame.h, frame.width / v_scale, frame.width, kPixelsPerXTick, headroom > 0.0);
    } else if (v_scale > h_scale) {
      // With headroom asked for, the spare room goes above (here) or right of (above) the data:
      // the legend's corner.
      Widen(frame.v, frame.height / h_scale, frame.height, kPixelsPerYTick, headroom > 0.0);
    }
  }
  return frame;
}

// ---------------------------------------------------------------------------------------
// SVG elements.

void AppendLine(std::string& out, Point a, Point b, std::string_view attributes) {
  out += "<line x1=\"" + Num(a.x) + "\" y1=\"" + Num(a.y) + "\" x2=\"" + Num(b.x) + "\" y2=\"" +
         Num(b.y) + "\" ";
  out += attributes;
  out += "/>\n";
}

void AppendCircle(std::string& out, Point center, double radius, std::string_view color) {
  out += "<circle cx=\"" + Num(center.x) + "\" cy=\"" + Num(center.y) + "\" r=\"" + Num(radius) +
         "\" fill=\"" + Escape(color) + "\"/>\n";
}

/// Text element with its baseline at `at`; nothing for empty text.
void AppendText(std::string& out, Point at, std::string_view text, std::string_view attributes) {
  if (text.empty()) return;
  out += "<text x=\"" + Num(at.x) + "\" y=\"" + Num(at.y) + "\"";
  if (!attributes.empty()) {
    out += ' ';
    out += attributes;
  }
  out += '>' + Escape(text) + "</text>\n";
}

std::string StrokeAttributes(const Series& series, std::string_view color) {
  std::string attributes = "fill=\"none\" stroke=\"" + Escape(color) + "\" stroke-width=\"" +
                           Num(kLineWidth) + "\" stroke-linejoin=\"round\"";
  if (series.dashed) attributes += " stroke-dasharray=\"6 4\"";
  return attributes;
}

/// |(x, y)| in pixels: sqrt(x^2 + y^2), not std::hypot, whose care against overflow and its last
/// bit cost several times as much; a figure's pixel distances are far from overflow, and the
/// two differ by about an ulp (the same SVG bytes for every built-in scenario).
double Length(double x, double y) { return std::sqrt(x * x + y * y); }

/// Distance from `p` to the segment from `a` to `b`.
double DistanceToSegment(Point p, Point a, Point b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double length_squared = dx * dx + dy * dy;
  const double t =
      length_squared > 0
          ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / length_squared, 0.0, 1.0)
          : 0.0;
  return Length(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

/// Douglas-Peucker: the subset of `points` (ends included) that stays within
/// `tolerance` pixels of the original line.
std::vector<Point> Simplify(const std::vector<Point>& points, double tolerance) {
  if (points.size() < 3) return points;
  std::vector<bool> keep(points.size(), false);
  keep.front() = keep.back() = true;
  std::vector<std::pair<std::size_t, std::size_t>> spans = {{0, points.size() - 1}};
  while (!spans.empty()) {
    const auto [first, last] = spans.back();
    spans.pop_back();
    double farthest_distance = tolerance;
    std::size_t farthest = first;
    for (std::size_t i = first + 1; i < last; ++i) {
      const double distance = DistanceToSegment(points[i], points[first], points[last]);
      if (distance > farthest_distance) {
        farthest_distance = distance;
        farthest = i;
      }
    }
    if (farthest != first) {
      keep[farthest] = true;
      spans.emplace_back(first, farthest);
      spans.emplace_back(farthest, last);
    }
  }
  std::vector<Point> kept;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (keep[i]) kept.push_back(points[i]);
  }
  return kept;
}

/// One unbroken piece of a line; a lone point becomes a dot so it stays visible.
void AppendPiece(std::string& out, const std::vector<Point>& piece, const Series& series,
                 std::string_view color) {
  if (piece.size() == 1) AppendCircle(out, piece.front(), kLineWidth, color);
  if (piece.size() < 2) return;
  out += "<polyline points=\"";
  for (std::size_t i = 0; i < piece.size(); ++i) {
    if (i > 0) out += ' ';
    out += Num(piece[i].x) + ',' + Num(piece[i].y);
  }
  out += "\" " + StrokeAttributes(series, color) + "/>\n";
}

/// Markers, or line pieces split at non-finite points and thinned to what is visible.
void AppendSeries(std::string& out, const Series& series, const Frame& frame, bool swap_xy,
                  std::string_view color) {
  const Oriented data = Orient(series, swap_xy);
  std::vector<Point> piece;
  std::optional<Point> skipped;  // last point dropped as too close; kept if it ends the piece
  const auto flush = [&] {
    if (skipped) piece.push_back(*skipped);
    AppendPiece(out, Simplify(piece, kLineTolerance), series, color);
    piece.clear();
    skipped.reset();
  };
  for (std::size_t i = 0; i < data.h.size(); ++i) {
    const Point p = frame.Map(data.h[i], data.v[i]);
    if (!IsFinite(p)) {
      flush();
    } else if (series.markers) {
      AppendCircle(out, p, kMarkerRadius, color);
    } else if (!piece.empty() &&
               Length(p.x - piece.back().x, p.y - piece.back().y) < kLineTolerance) {
      skipped = p;  // cheap pre-thinning; bounds the work Simplify has to do
    } else {
      piece.push_back(p);
      skipped.reset();
    }
  }
  flush();
}

/// Grid lines, tick labels and the frame around the plot area.
void AppendAxes(std::string& out, const Frame& frame) {
  const std::string grid = "stroke=\"" + std::string(kGridColor) + "\" stroke-width=\"1\"";
  const double bottom = frame.top + frame.height;
  for (const double tick : frame.h.ticks) {
    const double x = frame.Map(tick, frame.v.lo).x;
    AppendLine(out, {x, frame.top}, {x, bottom}, grid);
    AppendText(out, {x, bottom + 15}, frame.h.Label(tick), "text-anchor=\"middle\"");
  }
  for (const double tick : frame.v.ticks) {
    const double y = frame.Map(frame.h.lo, tick).y;
    AppendLine(out, {frame.left, y}, {frame.left + frame.width, y}, grid);
    AppendText(out, {frame.left - 6, y + kTextBaselineShift}, frame.v.Label(tick),
               "text-anchor=\"end\"");
  }
  out += "<rect x=\"" + Num(frame.left) + "\" y=\"" + Num(frame.top) + "\" width=\"" +
         Num(frame.width) + "\" height=\"" + Num(frame.height) + "\" fill=\"none\" stroke=\"" +
         std::string(kFrameColor) + "\"/>\n";
}

/// How much of the data each candidate box of the plot area would hide: the points of every
/// series that fall inside it, with each line segment sampled every few pixels (a sparse line
/// counts as well). One pass over the data for all the boxes; a segment whose bounding box (with
/// a margin far above rounding) misses every box has no sample inside any and is skipped.
template <std::size_t N>
std::array<long, N> CountCovered(const Panel& panel, const Frame& frame,
                                 const std::array<Point, N>& corners, double width, double height) {
  const auto inside = [&](const Point& p, const Point& c) {
    return p.x >= c.x && p.x <= c.x + width && p.y >= c.y && p.y <= c.y + height;
  };
  constexpr double kMargin = 1.0;  // px
  double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
  for (const Point& c : corners) {
    lo_x = std::min(lo_x, c.x), hi_x = std::max(hi_x, c.x + width);
    lo_y = std::min(lo_y, c.y), hi_y = std::max(hi_y, c.y + height);
  }
  std::array<long, N> covered{};
  for (const Series& series : panel.series) {
    const Oriented data = Orient(series, panel.swap_xy);
    bool has_previous = false;  // (a plain flag: GCC 12 warns falsely on std::optional<Point> here)
    Point previous{};
    for (std::size_t i = 0; i < data.h.size(); ++i) {
      const Point p = frame.Map(data.h[i], data.v[i]);
      if (!IsFinite(p)) {
        has_previous = false;
        continue;
      }
      const bool near = std::min(previous.x, p.x) <= hi_x + kMargin &&
                        std::max(previous.x, p.x) >= lo_x - kMargin &&
                        std::min(previous.y, p.y) <= hi_y + kMargin &&
                        std::max(previous.y, p.y) >= lo_y - kMargin;
      if (has_previous && !series.markers && near) {
        const double length = Length(p.x - previous.x, p.y - previous.y);
        const int pieces =
            length < 800.0 ? static_cast<int>(length / 4.0) : 200;  // no int cast of a huge length
        for (int k = 1; k < pieces; ++k) {
          const double f = static_cast<double>(k) / pieces;
          const Point q{previous.x + f * (p.x - previous.x), previous.y + f * (p.y - previous.y)};
          for (std::size_t c = 0; c < N; ++c) covered[c] += inside(q, corners[c]) ? 1 : 0;
        }
      }
      for (std::size_t c = 0; c < N; ++c) covered[c] += inside(p, corners[c]) ? 1 : 0;
      previous = p;
      has_previous = true;
    }
  }
  return covered;
}

/// Where the legend goes: the corner of the plot area where it hides the least data (top right,
/// top left, bottom right, bottom left: the first of the least), and how much it hides there.
struct LegendLayout {
  std::vector<std::size_t> entries;  ///< the labelled series
  double width{0.0}, height{0.0}, left{0.0}, top{0.0};
  long covered{0};
};

LegendLayout PlaceLegend(const Panel& panel, const Frame& frame) {
  LegendLayout out;
  std::size_t max_chars = 0;
  for (std::size_t i = 0; i < panel.series.size(); ++i) {
    if (panel.series[i].label.empty()) continue;
    out.entries.push_back(i);
    max_chars = std::max(max_chars, CountChars(panel.series[i].label));
  }
  if (out.entries.empty()) return out;
  out.width =
      3 * kLegendPadding + kLegendSampleLength + static_cast<double>(max_chars) * kApproxCharWidth;
  out.height = 2 * kLegendPadding + static_cast<double>(out.entries.size()) * kLegendRowHeight;
  const double right_left = frame.left + frame.width - kLegendInset - out.width;
  const double left_left = frame.left + kLegendInset;
  const double top_top = frame.top + kLegendInset;
  const double bottom_top = frame.top + frame.height - kLegendInset - out.height;
  const std::array<Point, 4> corners{Point{right_left, top_top}, Point{left_left, top_top},
                                     Point{right_left, bottom_top}, Point{left_left, bottom_top}};
  const std::array<long, 4> covered = CountCovered(panel, frame, corners, out.width, out.height);
  out.covered = -1;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    if (out.covered < 0 || covered[i] < out.covered) {
      out.covered = covered[i];
      out.left = corners[i].x;
      out.top = corners[i].y;
    }
  }
  return out;
}

void AppendLegend(std::string& out, const Panel& panel, const std::vector<std::string>& colors,
                  const LegendLayout& legend) {
  if (legend.entries.empty()) return;
  out += "<rect x=\"" + Num(legend.left) + "\" y=\"" + Num(legend.top) + "\" width=\"" +
         Num(legend.width) + "\" height=\"" + Num(legend.height) +
         "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#999999\"/>\n";
  for (std::size_t row = 0; row < legend.entries.size(); ++row) {
    const Series& series = panel.series[legend.entries[row]];
    const std::string& color = colors[legend.entries[row]];
    const double y =
        legend.top + kLegendPadding + (static_cast<double>(row) + 0.5) * kLegendRowHeight;
    const double sample_left = legend.left + kLegendPadding;
    if (series.markers) {
      AppendCircle(out, {sample_left + kLegendSampleLength / 2, y}, kMarkerRadius, color);
    } else {
      AppendLine(out, {sample_left, y}, {sample_left + kLegendSampleLength, y},
                 StrokeAttributes(series, color));
    }
    AppendText(out, {sample_left + kLegendSampleLength + kLegendPadding, y + kTextBaselineShift},
               series.label, "");
  }
}

/// Each series' colour: its own, or the next palette entry.
std::vector<std::string> ResolveColors(const Panel& panel) {
  std::vector<std::string> colors;
  std::size_t next = 0;
  for (const Series& series : panel.series) {
    colors.push_back(!series.color.empty() ? series.color
                                           : std::string(kPalette[next++ % kPalette.size()]));
  }
  return colors;
}

void AppendPanel(std::string& out, const Panel& panel, Point origin, const FigureOptions& options) {
  Frame frame = MakeFrame(panel, origin, options);
  // Where every corner would hide data, the vertical axis gets headroom for the legend (when it
  // leaves the data at least 40 % of the plot area), so the legend sits above the data.
  LegendLayout legend = PlaceLegend(panel, frame);
  const double headroom = legend.height + 2 * kLegendInset;
  if (legend.covered > 0 && headroom < 0.6 * frame.height) {
    frame = MakeFrame(panel, origin, options, headroom);
    legend = PlaceLegend(panel, frame);
  }
  AppendAxes(out, frame);

  const std::vector<std::string> colors = ResolveColors(panel);
  for (std::size_t i = 0; i < panel.series.size(); ++i) {
    AppendSeries(out, panel.series[i], frame, panel.swap_xy, colors[i]);
  }
  AppendLegend(out, panel, colors, legend);

  const double center_x = frame.left + frame.width / 2;
  const double center_y = frame.top + frame.height / 2;
  AppendText(out, {center_x, origin.y + 20}, panel.title,
             "text-anchor=\"middle\" font-size=\"13\" font-weight=\"bold\"");
  AppendText(out, {center_x, origin.y + options.panel_height - 10},
             panel.swap_xy ? panel.y_label : panel.x_label, "text-anchor=\"middle\"");
  const Point y_label_at{origin.x + 16, center_y};
  AppendText(out, y_label_at, panel.swap_xy ? panel.x_label : panel.y_label,
             "text-anchor=\"middle\" transform=\"rotate(-90 " + Num(y_label_at.x) + ' ' +
                 Num(y_label_at.y) + ")\"");
}

/// "'name'" or "#index" for error messages.
std::string Describe(const std::string& name, std::size_t index) {
  return name.empty() ? "#" + std::to_string(index) : "'" + name + "'";
}

void Validate(const std::vector<Panel>& panels, const FigureOptions& options) {
  if (options.columns < 1) {
    throw std::invalid_argument("RenderSvgFigure: columns must be >= 1, got " +
                                std::to_string(options.columns));
  }
  const auto check_size = [](double size, double margins, const char* name) {
    if (!std::isfinite(size) || size < margins + kMinPlotSize) {
      throw std::invalid_argument(std::string("RenderSvgFigure: ") + name + " must be at least " +
                                  Num(margins + kMinPlotSize) + " pixels, got " + Num(size));
    }
  };
  check_size(options.panel_width, kMarginLeft + kMarginRight, "panel_width");
  check_size(options.panel_height, kMarginTop + kMarginBottom, "panel_height");

  for (std::size_t p = 0; p < panels.size(); ++p) {
    for (std::size_t s = 0; s < panels[p].series.size(); ++s) {
      const Series& series = panels[p].series[s];
      if (series.xs().size() != series.ys().size()) {
        throw std::invalid_argument("RenderSvgFigure: series " + Describe(series.label, s) +
                                    " of panel " + Describe(panels[p].title, p) + " has " +
                                    std::to_string(series.xs().size()) + " x values but " +
                                    std::to_string(series.ys().size()) + " y values");
      }
    }
  }
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int target_count) {
  return ComputeTicks(lo, hi, target_count).values;
}

std::string RenderSvgFigure(const std::vector<Panel>& panels, const FigureOptions& options) {
  Validate(panels, options);

  const std::size_t columns =
      std::min(static_cast<std::size_t>(options.columns), std::max<std::size_t>(panels.size(), 1));
  const std::size_t rows = (panels.size() + columns - 1) / columns;
  const double title_height = options.title.empty() ? 0 : kFigureTitleHeight;
  const double width = static_cast<double>(columns) * options.panel_width;
  const double height = title_height + static_cast<double>(rows) * options.panel_height;

  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + Num(width) + "\" height=\"" +
         Num(height) + "\" viewBox=\"0 0 " + Num(width) + ' ' + Num(height) +
         "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  // A long title shrinks to fit the figure (bold sans-serif is about 0.62 em a character).
  const double title_chars = std::max<double>(static_cast<double>(options.title.size()), 1.0);
  const double title_size = std::clamp((width - 20.0) / (0.62 * title_chars), 8.0, 16.0);
  AppendText(out, {width / 2, 23}, options.title,
             "text-anchor=\"middle\" font-size=\"" + Num(title_size) + "\" font-weight=\"bold\"");
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const std::size_t row = i / columns;
    const std::size_t column = i % columns;
    const Point origin{static_cast<double>(column) * options.panel_width,
                       title_height + static_cast<double>(row) * options.panel_height};
    AppendPanel(out, panels[i], origin, options);
  }
  out += "</svg>\n";
  return out;
}

void WriteSvgFigure(const std::string& path, const std::vector<Panel>& panels,
                    const FigureOptions& options) {
  WriteFileAtomically(path, RenderSvgFigure(panels, options));
}

}  // namespace shoal::io
