// The outermost frame of palpa's programs (palpad, palpactl, palpa-sim): every error a program
// expects is answered inside its body with its own message; what escapes is a bug or an exhausted
// machine (std::bad_alloc), said in one line naming the program instead of std::terminate's abort.
#pragma once

#include <cstdio>
#include <exception>

namespace palpa {

inline constexpr int kExitSoftware = 70;  // EX_SOFTWARE (sysexits.h): an internal software error

template <class Body>
int run_program(const char* name, Body&& body) noexcept {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: unexpected error: %s\n", name, e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: unexpected error\n", name);
  }
  return kExitSoftware;
}

}  // namespace palpa
