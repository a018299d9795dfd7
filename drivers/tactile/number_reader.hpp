// Whitespace-separated ASCII numbers with their line, for the calibration file readers. Internal to
// drivers/tactile.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace palpa::tactile::detail {

class NumberReader {
 public:
  explicit NumberReader(std::string_view text) : text_(text) {}

  enum class Status { kOk, kEnd, kNotANumber, kNotFinite };

  // Reads the next token as a double. On kNotANumber / kNotFinite, token() is the offending text.
  Status next(double& value);
  bool at_end();  // only whitespace left
  std::size_t line() const noexcept { return token_line_; }
  std::string_view token() const noexcept { return token_; }

 private:
  void skip_space();
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  std::size_t token_line_ = 1;
  std::string_view token_;
};

// "'abc'" with the token cut to a readable length.
std::string quote_token(std::string_view token);

}  // namespace palpa::tactile::detail
