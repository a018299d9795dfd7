#include "tools/palpactl/spread_precision.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

namespace palpactl {
namespace {

bool positive_finite(double s) {
  return std::isfinite(s) && s > 0.0;
}

// The decimal place of a spread's second significant digit: 1 for 7.3, 5 for 0.00023, -1 for 730
// (tens). Taken after rounding, so that 9.96 (→ 10) gets 0 and not 1.
int decimals_of(double spread) {
  int decimals = 1 - static_cast<int>(std::floor(std::log10(spread)));
  if (std::round(spread * std::pow(10.0, decimals)) >= 100.0) {
    --decimals;
  }
  return decimals;
}

std::string printed_fixed(int decimals, double v) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.*f", decimals, v);
  return buf.data();
}

// v at `decimals` places; a negative count rounds to tens, hundreds … A value that rounds to zero
// has no sign.
std::string fixed(double v, int decimals) {
  if (decimals < 0) {
    const double unit = std::pow(10.0, -decimals);
    v = std::round(v / unit) * unit;
    decimals = 0;
  }
  std::string s = printed_fixed(decimals, v);
  if (s.front() == '-' && s.find_first_not_of("-0.") == std::string::npos) {
    s.erase(0, 1);
  }
  return s;
}

}  // namespace

std::optional<std::string> with_spread(double value, double spread) {
  if (!std::isfinite(value) || !positive_finite(spread)) {
    return std::nullopt;
  }
  const int decimals = decimals_of(spread);
  return fixed(value, decimals) + " ± " + fixed(spread, decimals);
}

std::string spread_text(double spread) {
  if (!positive_finite(spread)) {
    std::array<char, 64> buf{};
    std::snprintf(buf.data(), buf.size(), "%g", spread);
    return buf.data();
  }
  return fixed(spread, decimals_of(spread));
}

}  // namespace palpactl
