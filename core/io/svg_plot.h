#pragma once
/// @file
/// Small, dependency-free line plots rendered as standalone SVG documents.
///
/// Typical use:
/// @code
///   shoal::io::Series truth;
///   truth.label = "truth";
///   truth.x = time_s;
///   truth.y = altitude_m;
///   shoal::io::Panel panel;
///   panel.title = "Altitude";
///   panel.x_label = "Time (s)";
///   panel.y_label = "Height (m)";
///   panel.series.push_back(truth);
///   shoal::io::WriteSvgFigure("out/altitude.svg", {panel});
/// @endcode
/// Output is deterministic: the same input always gives byte-identical SVG. Lines are
/// thinned to what is visible (within half a pixel), so long series give small files.

#include <string>
#include <vector>

namespace shoal::io {

/// One curve (or set of markers) in a panel.
struct Series {
  /// Shown in the legend; empty = not in legend.
  std::string label;
  /// Point coordinates, same length (rendering throws std::invalid_argument naming the
  /// series otherwise). Points where x or y is NaN/Inf are skipped and break the line.
  std::vector<double> x, y;
  /// Any SVG colour ("#1f77b4", "red", ...); empty = next colour of a fixed,
  /// colour-blind-safe palette (Okabe-Ito), restarting in every panel.
  std::string color;
  /// Draw the line dashed.
  bool dashed = false;
  /// Small circles at points instead of a line (for e.g. start points).
  bool markers = false;
  /// Instead of `x` / `y` when set (last, so that aggregate initialisers keep their meaning):
  /// coordinates owned elsewhere that outlive the rendering (a column of a simulation result),
  /// so a figure of a big formation does not copy every column.
  const std::vector<double>* x_view = nullptr;
  const std::vector<double>* y_view = nullptr;

  /// The coordinates drawn: `*x_view` if set, else `x` (likewise y).
  const std::vector<double>& xs() const { return x_view != nullptr ? *x_view : x; }
  const std::vector<double>& ys() const { return y_view != nullptr ? *y_view : y; }
};

/// One set of axes with its series.
struct Panel {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  /// Same metres per pixel on both axes (trajectory plots); the axis with spare room is
  /// widened around its centre.
  bool equal_aspect = false;
  /// Plot y horizontally and x vertically (NED maps: East right, North up). x_label and
  /// y_label still belong to the data's x and y, so they swap places on screen too.
  bool swap_xy = false;
};

/// Layout of the whole figure.
struct FigureOptions {
  /// Panels per row (>= 1).
  int columns = 1;
  /// Size of each panel's cell in pixels (must leave room for the margins).
  double panel_width = 520;
  double panel_height = 300;
  /// Figure title above all panels; empty = none.
  std::string title;
};

/// Renders panels in a grid (row-major) as one SVG document.
/// Each axis gets round ticks (see NiceTicks) that cover the finite data; empty or
/// constant data gets a padded range. All text is XML-escaped.
/// @throws std::invalid_argument if a series has x and y of different lengths, or the
///         options are unusable (columns < 1, panel too small or non-finite).
std::string RenderSvgFigure(const std::vector<Panel>& panels, const FigureOptions& options = {});

/// Renders and writes with WriteFileAtomically.
/// @throws std::invalid_argument as RenderSvgFigure, std::runtime_error if writing fails.
void WriteSvgFigure(const std::string& path, const std::vector<Panel>& panels,
                    const FigureOptions& options = {});

/// Evenly spaced "nice" tick values (step 1, 2 or 5 x 10^k) covering [lo, hi]:
/// the first tick is <= min(lo, hi), the last >= max(lo, hi), and there are about
/// `target_count` of them (at least 2, at most 1.5 * (target_count - 1) + 3). Ticks are
/// the doubles nearest to the round decimal values (e.g. exactly 0.3, not
/// 0.30000000000000004). A degenerate range (lo == hi, up to 1e-12 relative) is padded
/// first: by 10% of |lo|, or by 1 if lo is (nearly) 0. If round ticks would overflow
/// (ranges near the double limit), the result is just {lo, hi}.
/// @param target_count Desired number of ticks, clamped to [2, 1000].
/// @throws std::invalid_argument if lo or hi is not finite.
std::vector<double> NiceTicks(double lo, double hi, int target_count = 5);

}  // namespace shoal::io
