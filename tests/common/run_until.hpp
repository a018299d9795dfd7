// Drives an io_context from a test until a condition holds: a hang guard, not a timing check.
#pragma once

#include <chrono>
#include <functional>

#include "palpa/asio.hpp"

namespace palpa::test {

// Runs `io` until `done` holds; false if it does not within `limit`.
inline bool run_until(asio::io_context& io, const std::function<bool()>& done,
                      std::chrono::milliseconds limit = std::chrono::seconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) {
      return false;
    }
    if (io.stopped()) {
      io.restart();
    }
    io.run_one_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace palpa::test
