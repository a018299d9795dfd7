#include "tools/palpactl/svg_plot.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <sstream>
#include <utility>

namespace palpactl::svg {
namespace {

// The plot area inside the panel: room for the title and legend above, the tick labels and the
// axis label left and below, the reference lines' labels right.
constexpr int kLeft = 72;
constexpr int kRight = 64;
constexpr int kTop = 52;
constexpr int kBottom = 46;
constexpr int kMaxTicks = 50;
constexpr const char* kFont = "font-family=\"sans-serif\"";

// A coordinate or size in pixels, one decimal: the SVG stays small and diffs read well.
std::string px(double v) {
  if (!std::isfinite(v)) {
    return "0";
  }
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed, 1);
  return {buf.data(), r.ptr};
}

Range fixed_or(const std::optional<Range>& fixed, const std::vector<double>& values) {
  if (fixed && std::isfinite(fixed->lo) && std::isfinite(fixed->hi) && fixed->hi > fixed->lo) {
    return *fixed;
  }
  return data_range(values).value_or(Range{});
}

void text_at(std::ostringstream& out, double x, double y, const std::string& text,
             const char* anchor, int size, const char* extra = "") {
  out << "<text x=\"" << px(x) << "\" y=\"" << px(y) << "\" text-anchor=\"" << anchor
      << "\" font-size=\"" << size << "\" " << kFont << extra << ">" << escape(text) << "</text>";
}

}  // namespace

std::string escape(std::string_view text) {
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
        out += "&#39;";
        break;
      default:
        if ((static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') || c == '\x7f') {
          out += "\xEF\xBF\xBD";  // U+FFFD
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::optional<Range> data_range(const std::vector<double>& values, double min_span) {
  bool any = false;
  double lo = 0.0;
  double hi = 0.0;
  for (const double v : values) {
    if (!std::isfinite(v)) {
      continue;
    }
    lo = any ? std::min(lo, v) : v;
    hi = any ? std::max(hi, v) : v;
    any = true;
  }
  if (!any) {
    return std::nullopt;
  }
  const double span = hi - lo;
  if (!(span > 1e-12 * std::max(std::abs(lo), std::abs(hi)))) {
    const double mid = 0.5 * (lo + hi);
    const double half = std::max(0.05 * std::abs(mid),
                                 (std::isfinite(min_span) && min_span > 0.0 ? min_span : 1.0) / 2);
    return Range{mid - half, mid + half};
  }
  return Range{lo - 0.05 * span, hi + 0.05 * span};
}

std::vector<double> ticks(const Range& range, int target) {
  const double span = range.hi - range.lo;
  if (!std::isfinite(span) || !(span > 0.0) || target < 1) {
    return {range.lo};
  }
  const double raw = span / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) {
      break;
    }
  }
  std::vector<double> out;
  const double first = std::ceil(range.lo / step - 1e-9);
  for (int i = 0; i < kMaxTicks; ++i) {
    const double t = (first + i) * step;
    if (t > range.hi + step * 1e-9) {
      break;
    }
    out.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  }
  return out;
}

std::string tick_text(double value, double step) {
  if (!std::isfinite(value)) {
    return "n/a";
  }
  std::array<char, 64> buf{};
  const double a = std::abs(value);
  const double s = std::isfinite(step) && step > 0.0 ? step : std::max(a, 1.0);
  std::to_chars_result r{};
  if (a >= 1e6 || s < 1e-4) {
    r = std::to_chars(buf.data(), buf.data() + buf.size(), value, std::chars_format::general, 3);
  } else {
    const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(s) + 1e-9)), 0, 6);
    r = std::to_chars(buf.data(), buf.data() + buf.size(), value, std::chars_format::fixed,
                      decimals);
  }
  std::string text(buf.data(), r.ptr);
  if (text.starts_with('-') && text.find_first_not_of("-0.") == std::string::npos) {
    text.erase(0, 1);  // "-0.0" → "0.0"
  }
  return text;
}

Plot::Plot(std::string title, std::string x_label, std::string y_label)
    : title_(std::move(title)), x_label_(std::move(x_label)), y_label_(std::move(y_label)) {}

bool Plot::has_data() const {
  for (const auto& s : series_) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        return true;
      }
    }
  }
  return false;
}

std::string empty_panel(const std::string& title, const std::string& text, int width, int height) {
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" viewBox=\"0 0 " << width << " " << height << "\" class=\"plot empty\">";
  out << "<rect x=\"0.5\" y=\"0.5\" width=\"" << width - 1 << "\" height=\"" << height - 1
      << "\" fill=\"#fafafa\" stroke=\"#cccccc\"/>";
  text_at(out, width / 2.0, 24, title, "middle", 15, " font-weight=\"bold\"");
  text_at(out, width / 2.0, height / 2.0, text, "middle", 14, " fill=\"#777777\"");
  out << "</svg>";
  return out.str();
}

std::string Plot::render(int width, int height) const {
  width = std::max(width, kLeft + kRight + 40);
  height = std::max(height, kTop + kBottom + 40);
  if (!has_data()) {
    return empty_panel(title_, empty_text_, width, height);
  }
  // Only the points with both coordinates finite set the axes; the bands and lines follow them.
  std::vector<double> xs;
  std::vector<double> ys;
  for (const auto& s : series_) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        xs.push_back(s.x[i]);
        ys.push_back(s.y[i]);
      }
    }
  }
  for (const auto& l : lines_) {
    ys.push_back(l.y);
  }
  const Range xr = fixed_or(x_range_, xs);
  const Range yr = fixed_or(y_range_, ys);
  const double pw = width - kLeft - kRight;
  const double ph = height - kTop - kBottom;
  const auto to_x = [&](double x) { return (x - xr.lo) / (xr.hi - xr.lo) * pw; };
  const auto to_y = [&](double y) { return ph - (y - yr.lo) / (yr.hi - yr.lo) * ph; };

  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" viewBox=\"0 0 " << width << " " << height << "\" class=\"plot\">";
  out << "<rect x=\"0\" y=\"0\" width=\"" << width << "\" height=\"" << height
      << "\" fill=\"#ffffff\"/>";
  text_at(out, width / 2.0, 20, title_, "middle", 15, " font-weight=\"bold\"");
  // Legend: one row under the title.
  double lx = kLeft;
  for (const auto& s : series_) {
    if (s.name.empty()) {
      continue;
    }
    out << "<rect x=\"" << px(lx) << "\" y=\"30\" width=\"14\" height=\"8\" fill=\""
        << escape(s.colour) << "\"/>";
    text_at(out, lx + 18, 38, s.name, "start", 11);
    lx += 30 + 6.5 * static_cast<double>(s.name.size());
  }

  // The plot area: a nested <svg> clips whatever lies outside the axes, with no id to collide
  // with the report's other plots.
  out << "<g transform=\"translate(" << kLeft << "," << kTop << ")\">";
  out << "<rect x=\"0\" y=\"0\" width=\"" << px(pw) << "\" height=\"" << px(ph)
      << "\" fill=\"#ffffff\" stroke=\"#888888\"/>";
  out << "<svg x=\"0\" y=\"0\" width=\"" << px(pw) << "\" height=\"" << px(ph) << "\">";
  for (const auto& b : bands_) {
    if (!std::isfinite(b.x0) || !std::isfinite(b.x1)) {
      continue;
    }
    const double x0 = std::clamp(to_x(std::min(b.x0, b.x1)), 0.0, pw);
    const double x1 = std::clamp(to_x(std::max(b.x0, b.x1)), 0.0, pw);
    out << "<rect x=\"" << px(x0) << "\" y=\"0\" width=\"" << px(std::max(x1 - x0, 0.5))
        << "\" height=\"" << px(ph) << "\" fill=\"" << escape(b.colour) << "\"/>";
    text_at(out, 0.5 * (x0 + x1), 12, b.label, "middle", 10, " fill=\"#555555\"");
  }
  const std::vector<double> xt = ticks(xr);
  const std::vector<double> yt = ticks(yr);
  for (const double t : xt) {
    out << "<line x1=\"" << px(to_x(t)) << "\" y1=\"0\" x2=\"" << px(to_x(t)) << "\" y2=\""
        << px(ph) << "\" stroke=\"#e0e0e0\"/>";
  }
  for (const double t : yt) {
    out << "<line x1=\"0\" y1=\"" << px(to_y(t)) << "\" x2=\"" << px(pw) << "\" y2=\""
        << px(to_y(t)) << "\" stroke=\"#e0e0e0\"/>";
  }
  for (const auto& l : lines_) {
    if (!std::isfinite(l.y)) {
      continue;
    }
    out << "<line x1=\"0\" y1=\"" << px(to_y(l.y)) << "\" x2=\"" << px(pw) << "\" y2=\""
        << px(to_y(l.y)) << "\" stroke=\"" << escape(l.colour)
        << "\" stroke-width=\"1.5\" stroke-dasharray=\"6 3\"/>";
  }
  for (const auto& s : series_) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    const std::string colour = escape(s.colour);
    if (s.mark == Mark::kLine) {
      // A non-finite point breaks the line.
      std::string points;
      const auto flush = [&] {
        if (!points.empty()) {
          out << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.2\""
              << (s.dashed ? " stroke-dasharray=\"5 3\"" : "") << " points=\"" << points << "\"/>";
          points.clear();
        }
      };
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
          flush();
          continue;
        }
        points += px(to_x(s.x[i])) + "," + px(to_y(s.y[i])) + " ";
      }
      flush();
      continue;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        continue;
      }
      const double x = to_x(s.x[i]);
      const double y = to_y(s.y[i]);
      if (s.mark == Mark::kDots) {
        out << "<circle cx=\"" << px(x) << "\" cy=\"" << px(y) << "\" r=\"3\" fill=\"" << colour
            << "\"/>";
      } else if (s.mark == Mark::kRings) {
        out << "<circle cx=\"" << px(x) << "\" cy=\"" << px(y)
            << "\" r=\"9\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2.5\"/>";
      } else {
        out << "<path d=\"M" << px(x) << " " << px(y - 6) << " L" << px(x + 6) << " " << px(y)
            << " L" << px(x) << " " << px(y + 6) << " L" << px(x - 6) << " " << px(y)
            << " Z\" fill=\"" << colour << "\" stroke=\"#000000\"/>";
      }
    }
  }
  for (const auto& note : notes_) {
    if (std::isfinite(note.x) && std::isfinite(note.y)) {
      text_at(out, to_x(note.x) + 5, to_y(note.y) - 5, note.text, "start", 10);
    }
  }
  out << "</svg>";
  // Ticks and labels outside the clipped area.
  const double x_step = xt.size() > 1 ? xt[1] - xt[0] : xr.hi - xr.lo;
  const double y_step = yt.size() > 1 ? yt[1] - yt[0] : yr.hi - yr.lo;
  for (const double t : xt) {
    text_at(out, to_x(t), ph + 16, tick_text(t, x_step), "middle", 11);
  }
  for (const double t : yt) {
    text_at(out, -6, to_y(t) + 4, tick_text(t, y_step), "end", 11);
  }
  for (const auto& l : lines_) {
    if (std::isfinite(l.y) && l.y >= yr.lo && l.y <= yr.hi) {
      text_at(out, pw + 4, to_y(l.y) + 4, l.label, "start", 11,
              (" fill=\"" + escape(l.colour) + "\"").c_str());
    }
  }
  text_at(out, pw / 2, ph + 36, x_label_, "middle", 12);
  out << "<text transform=\"translate(" << -56 << "," << px(ph / 2)
      << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\" " << kFont << ">"
      << escape(y_label_) << "</text>";
  out << "</g></svg>";
  return out.str();
}

std::string bar_chart(const std::string& title, const std::vector<Bar>& bars, int width) {
  constexpr int kRow = 26;
  constexpr int kLabel = 200;
  const int height = 44 + kRow * static_cast<int>(std::max<std::size_t>(bars.size(), 1)) + 10;
  if (bars.empty()) {
    return empty_panel(title, "no data", width, 120);
  }
  const double bw = std::max(width - kLabel - 80, 40);
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" viewBox=\"0 0 " << width << " " << height << "\" class=\"plot bars\">";
  out << "<rect x=\"0\" y=\"0\" width=\"" << width << "\" height=\"" << height
      << "\" fill=\"#ffffff\"/>";
  text_at(out, width / 2.0, 20, title, "middle", 15, " font-weight=\"bold\"");
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const double y = 40.0 + kRow * static_cast<double>(i);
    const bool finite = std::isfinite(bars[i].value);
    const double v = finite ? std::clamp(bars[i].value, 0.0, 1.0) : 0.0;
    text_at(out, kLabel - 8, y + 16, bars[i].label, "end", 12);
    out << "<rect x=\"" << kLabel << "\" y=\"" << px(y + 4) << "\" width=\"" << px(bw)
        << "\" height=\"16\" fill=\"#f0f0f0\"/>";
    out << "<rect x=\"" << kLabel << "\" y=\"" << px(y + 4) << "\" width=\"" << px(v * bw)
        << "\" height=\"16\" fill=\"" << (i == 0 ? "#2ca02c" : "#1f77b4") << "\"/>";
    text_at(out, kLabel + bw + 6, y + 16, finite ? tick_text(bars[i].value, 0.001) : "n/a", "start",
            12);
  }
  out << "</svg>";
  return out.str();
}

}  // namespace palpactl::svg
