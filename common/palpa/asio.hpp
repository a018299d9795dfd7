// The one way palpa includes Boost.Asio.
//
// Boost 1.74's Asio uses std::exchange without including <utility>; with GCC 12 in C++20 mode the
// transitive include is gone and the build fails. Including <utility> first fixes it, and keeping
// the include in one header keeps the fix in one place.
#pragma once

#include <utility>

#include <boost/asio.hpp>

namespace palpa {
namespace asio = boost::asio;
using error_code = boost::system::error_code;
}  // namespace palpa
