#include "drivers/tactile/linear_calibration.hpp"

#include "drivers/tactile/number_reader.hpp"

#include <cstdio>

namespace palpa::tactile {

Result<LinearCalibration> LinearCalibration::parse(std::string_view text, const std::string& name) {
  LinearMatrix k = LinearMatrix::Zero();
  int row = 0;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t eol = text.find('\n', pos);
    const std::string_view line =
        text.substr(pos, eol == std::string_view::npos ? std::string_view::npos : eol - pos);
    pos = eol == std::string_view::npos ? text.size() + 1 : eol + 1;
    ++line_no;
    detail::NumberReader reader(line);
    if (reader.at_end()) {
      continue;  // blank lines carry nothing
    }
    if (row == 6) {
      return fail(name + ": line " + std::to_string(line_no) + ": more than 6 rows");
    }
    const std::string where =
        name + ": line " + std::to_string(line_no) + ": row " + std::to_string(row + 1);
    int col = 0;
    double value = 0.0;
    for (;;) {
      const auto status = reader.next(value);
      if (status == detail::NumberReader::Status::kEnd) {
        break;
      }
      if (status == detail::NumberReader::Status::kNotANumber) {
        return fail(where + ", column " + std::to_string(col + 1) + ": not a number " +
                    detail::quote_token(reader.token()));
      }
      if (status == detail::NumberReader::Status::kNotFinite) {
        return fail(where + ", column " + std::to_string(col + 1) + ": not a finite number " +
                    detail::quote_token(reader.token()));
      }
      if (col == static_cast<int>(kTaxelCount)) {
        return fail(where + ": more than 25 numbers");
      }
      k(row, col) = value;
      ++col;
    }
    if (col != static_cast<int>(kTaxelCount)) {
      return fail(where + ": " + std::to_string(col) + " numbers, expected 25");
    }
    ++row;
  }
  if (row != 6) {
    return fail(name + ": " + std::to_string(row) + " rows, expected 6 (Fx Fy Fz Mx My Mz)");
  }
  return LinearCalibration(k);
}

std::string LinearCalibration::format(const LinearMatrix& k) {
  std::string out;
  char number[32];
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < static_cast<int>(kTaxelCount); ++c) {
      std::snprintf(number, sizeof number, c == 0 ? "%.10E" : " %.10E", k(r, c));
      out += number;
    }
    out += '\n';
  }
  return out;
}

}  // namespace palpa::tactile
