// Any text into the NET_FILE and linear calibration readers; what they accept is evaluated.
#include "drivers/tactile/linear_calibration.hpp"
#include "drivers/tactile/network_calibration.hpp"

#include <cstdint>
#include <cstdlib>
#include <string_view>

using namespace palpa::tactile;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const Volts v = Volts::LinSpaced(-0.5, 0.5);
  Wrench w;
  auto net = NetworkCalibration::parse(text, "NET_FILE.txt");
  if (net.ok()) {
    net->evaluate(v, w);
  } else if (net.error().message.rfind("NET_FILE.txt: ", 0) != 0) {
    std::abort();  // every error names the file
  }
  auto lin = LinearCalibration::parse(text, "K.txt");
  if (lin.ok()) {
    lin->evaluate(v, w);
  }
  return 0;
}
