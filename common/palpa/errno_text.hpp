// The text of an errno value, the one way palpa turns a system error number into words.
//
// Why not std::strerror: it may return a pointer into a static buffer that another thread's call
// overwrites (clang-tidy concurrency-mt-unsafe), and palpad formats errors on the io thread, the
// workers and the store's writer at once. strerror_r writes into the caller's buffer; glibc's GNU
// variant (the one <cstring> declares under _GNU_SOURCE, which g++ defines) returns the message,
// which is either that buffer or a static immutable string.
#pragma once

#include <array>
#include <cstring>
#include <string>

namespace palpa {

inline std::string errno_text(int error_number) {
  std::array<char, 256> buffer{};
  return {strerror_r(error_number, buffer.data(), buffer.size())};
}

}  // namespace palpa
