// How palpactl shows an estimate to people (estimate, explore, run): one aligned line per
// quantity, with its spread, then the warnings.
#pragma once

#include <iosfwd>

#include "estimation/estimate.hpp"

namespace palpactl {

void print_estimate(std::ostream& out, const palpa::estimation::Estimate& estimate);

}  // namespace palpactl
