#pragma once
// The one progress line of the long commands (tune, simulate, montecarlo, worst-case, soak) on
// their error stream (standard error for the tool):
//   <command>: <label> [########........] <done>/<total>, <elapsed> s, about <left> s left
// redrawn in place on a terminal, and otherwise printed at most once a second and whenever a
// count completes (each of tune's rounds).
// The time left is the elapsed time scaled by the fraction still to do, unless the caller knows
// better (tune's search, whose rounds are decided one at a time). A line on a null stream, or a
// disabled one, prints nothing. Internal to the commands and the CLI.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

namespace shoal::commands {

class ProgressLine {
 public:
  /// `quiet_s`: nothing is printed before this many seconds (short runs stay silent).
  /// Writes to `err` (nothing when null); redrawn in place when `err` is std::cerr on a terminal.
  explicit ProgressLine(std::string command, double quiet_s = 0.0, std::ostream* err = &std::cerr)
      : command_(std::move(command)),
        quiet_s_(quiet_s),
        err_(err),
        tty_(err == &std::cerr && ::isatty(STDERR_FILENO) != 0) {}

  /// `done` of `total` (counted), with an optional label before the bar and an estimate of the
  /// seconds left (NaN: from the fraction done).
  void Count(long done, long total, const std::string& label = "", double remaining = NAN) {
    Print(total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0, label,
          std::to_string(done) + "/" + std::to_string(total), remaining);
  }

  /// A fraction in [0, 1] with a label saying what it is ("t = 12.0 of 365.7 s").
  void Fraction(double fraction, const std::string& label, double remaining = NAN) {
    Print(fraction, label, "", remaining);
  }

  [[nodiscard]] double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  void Print(double fraction, const std::string& label, const std::string& counts,
             double remaining) {
    if (err_ == nullptr) return;
    const double elapsed = Elapsed();
    const bool end = fraction >= 1.0;
    if (elapsed < quiet_s_ && !end) return;
    if (!tty_ && !end && elapsed - last_ < 1.0) return;
    last_ = elapsed;
    constexpr int kWidth = 24;
    const double f = std::isfinite(fraction) ? std::min(1.0, std::max(0.0, fraction)) : 0.0;
    const int filled = static_cast<int>(kWidth * f);
    std::ostringstream line;
    line << command_ << ": " << (label.empty() ? "" : label + " ") << "["
         << std::string(static_cast<std::size_t>(filled), '#')
         << std::string(static_cast<std::size_t>(kWidth - filled), '.') << "]"
         << (counts.empty() ? "" : " " + counts) << ", " << std::fixed << std::setprecision(1)
         << elapsed << " s";
    const double left = std::isfinite(remaining) ? remaining
                        : f > 0.0                ? elapsed * (1.0 - f) / f
                                                 : NAN;
    if (!end && std::isfinite(left)) line << ", about " << left << " s left";
    if (tty_) {
      *err_ << "\r" << line.str() << "   " << (end ? "\n" : "") << std::flush;
    } else {
      *err_ << line.str() << "\n";
    }
  }

  std::string command_;
  double quiet_s_;
  std::ostream* err_;
  bool tty_;
  std::chrono::steady_clock::time_point start_{std::chrono::steady_clock::now()};
  double last_{-1.0};
};

}  // namespace shoal::commands
