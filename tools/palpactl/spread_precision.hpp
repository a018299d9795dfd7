// A value and its spread as a person should read them: the spread to two significant digits, the
// value to the same decimal place (issue 20: "3414.6 ± 7.3318 N/m" claims digits the spread does
// not justify; it is "3414.6 ± 7.3 N/m"). Used for every estimate palpactl prints
// (estimate_text.cpp).
#pragma once

#include <optional>
#include <string>

namespace palpactl {

// "v ± s" with s at two significant digits and v rounded to s's last digit (to tens, hundreds …
// when s is that large: 3414.6 ± 730 → "3410 ± 730"). Nothing when the spread is 0, negative or
// not finite, or the value not finite: such a spread says nothing of the precision, and the caller
// prints the value its own way.
std::optional<std::string> with_spread(double value, double spread);

// The spread alone at two significant digits ("not observable (± 1.3)"); one that is not positive
// and finite as %g prints it.
std::string spread_text(double spread);

}  // namespace palpactl
