#include "drivers/tactile/number_reader.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

namespace palpa::tactile::detail {

void NumberReader::skip_space() {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c == '\n') {
      ++line_;
    } else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') {
      break;
    }
    ++pos_;
  }
}

bool NumberReader::at_end() {
  skip_space();
  return pos_ >= text_.size();
}

NumberReader::Status NumberReader::next(double& value) {
  skip_space();
  if (pos_ >= text_.size()) {
    return Status::kEnd;
  }
  const std::size_t start = pos_;
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
      break;
    }
    ++pos_;
  }
  token_ = text_.substr(start, pos_ - start);
  token_line_ = line_;
  std::string_view digits = token_;
  // from_chars takes no leading '+'; C's %lf (what the reference reader uses) does.
  if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-' && digits[1] != '+') {
    digits.remove_prefix(1);
  }
  const char* first = digits.data();
  const char* last = digits.data() + digits.size();
  const auto [end, ec] = std::from_chars(first, last, value);
  if (end != last || (ec != std::errc() && ec != std::errc::result_out_of_range)) {
    return Status::kNotANumber;
  }
  if (ec == std::errc::result_out_of_range || !std::isfinite(value)) {
    return Status::kNotFinite;
  }
  return Status::kOk;
}

std::string quote_token(std::string_view token) {
  constexpr std::size_t kShown = 24;
  std::string out = "'";
  if (token.size() > kShown) {
    out.append(token.substr(0, kShown));
    out.append("...");
  } else {
    out.append(token);
  }
  out.push_back('\'');
  return out;
}

}  // namespace palpa::tactile::detail
