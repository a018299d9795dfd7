#include "drivers/tactile/calibration.hpp"

#include "drivers/tactile/linear_calibration.hpp"
#include "drivers/tactile/network_calibration.hpp"
#include "palpa/errno_text.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace palpa::tactile {

Result<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return fail(path + ": cannot open: " + palpa::errno_text(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    return fail(path + ": read error");
  }
  return text.str();
}

Result<std::unique_ptr<Calibration>> load_calibration(const std::string& path,
                                                      CalibrationFormat format) {
  if (format == CalibrationFormat::kAuto) {
    const auto slash = path.find_last_of('/');
    const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
    format =
        base.rfind("NET_FILE", 0) == 0 ? CalibrationFormat::kNetwork : CalibrationFormat::kLinear;
  }
  auto text = read_text_file(path);
  if (!text) {
    return fail(text.error());
  }
  if (format == CalibrationFormat::kNetwork) {
    auto net = NetworkCalibration::parse(*text, path);
    if (!net) {
      return fail(net.error());
    }
    return std::unique_ptr<Calibration>(
        std::make_unique<NetworkCalibration>(std::move(net).value()));
  }
  auto lin = LinearCalibration::parse(*text, path);
  if (!lin) {
    return fail(lin.error());
  }
  return std::unique_ptr<Calibration>(std::make_unique<LinearCalibration>(std::move(lin).value()));
}

}  // namespace palpa::tactile
