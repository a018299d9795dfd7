// palpa's small SVG plot writer for the run report (run_report.hpp): line, point, band and bar
// plots as inline SVG text, every string escaped. Debian 12 has no C++ SVG plotting library worth
// a dependency (PLplot draws through runtime drivers, gnuplot-iostream needs gnuplot, QCustomPlot
// needs Qt), and the report needs only axes, lines, points, shaded spans and bars.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace palpactl::svg {

// Text for HTML and SVG, in element content and in quoted attributes: & < > " ' as entities;
// control characters other than tab and newline, which HTML does not allow, as U+FFFD.
std::string escape(std::string_view text);

// A closed interval of an axis.
struct Range {
  double lo = 0.0;
  double hi = 1.0;
};

// The range of the finite values of `values` (NaN and ±inf skipped), widened by 5 % each side.
// Degenerate data still gets an axis: one value or all equal → the value ± max(5 % of |value|, 1
// unit of `min_span`/2). Nothing when no value is finite.
std::optional<Range> data_range(const std::vector<double>& values, double min_span = 1.0);

// "Nice" tick positions (1, 2 or 5 × 10^k apart) inside `range`, about `target` of them.
std::vector<double> ticks(const Range& range, int target = 6);

// A tick label without float noise: 0.1 + 0.2 prints as "0.3".
std::string tick_text(double value, double step);

enum class Mark { kLine, kDots, kDiamonds, kRings };

struct Series {
  std::string name{};  // the legend's text
  std::vector<double> x{};
  std::vector<double> y{};
  std::string colour = "#1f77b4";
  Mark mark = Mark::kLine;
  bool dashed = false;
};

// A shaded span of x (a phase), with its name written at the top.
struct Band {
  double x0 = 0.0;
  double x1 = 0.0;
  std::string label{};
  std::string colour = "#eeeeee";
};

// A horizontal reference line (μ_s, μ_k) with its label at the right end.
struct HLine {
  double y = 0.0;
  std::string label{};
  std::string colour = "#d62728";
};

// A text at a data point (a pose's number).
struct Note {
  double x = 0.0;
  double y = 0.0;
  std::string text{};
};

class Plot {
 public:
  Plot(std::string title, std::string x_label, std::string y_label);

  void add(Series series) { series_.push_back(std::move(series)); }
  void add(Band band) { bands_.push_back(std::move(band)); }
  void add(HLine line) { lines_.push_back(std::move(line)); }
  void add(Note note) { notes_.push_back(std::move(note)); }
  // Fixed axis ranges instead of the data's (the unit circle of a projection).
  void set_x_range(Range r) { x_range_ = r; }
  void set_y_range(Range r) { y_range_ = r; }
  // Shown instead of the plot when there is nothing finite to draw ("no squeeze phase").
  void set_empty_text(std::string text) { empty_text_ = std::move(text); }

  // True when some series has a point with both coordinates finite.
  bool has_data() const;

  // One <svg> element of `width` × `height` pixels; a "no data" panel when has_data() is false.
  std::string render(int width, int height) const;

 private:
  std::string title_;
  std::string x_label_;
  std::string y_label_;
  std::vector<Series> series_;
  std::vector<Band> bands_;
  std::vector<HLine> lines_;
  std::vector<Note> notes_;
  std::optional<Range> x_range_;
  std::optional<Range> y_range_;
  std::string empty_text_ = "no data";
};

struct Bar {
  std::string label{};
  double value = 0.0;  // a probability, 0…1
};

// Horizontal bars of values in [0, 1] (non-finite values are drawn as 0 and labelled "n/a");
// a "no data" panel when `bars` is empty.
std::string bar_chart(const std::string& title, const std::vector<Bar>& bars, int width);

// A panel of `width` × `height` with only `title` and `text` in it.
std::string empty_panel(const std::string& title, const std::string& text, int width, int height);

}  // namespace palpactl::svg
