// Any bytes into the frame decoder, and 50-byte chunks through bias, filter and calibration.
#include "drivers/tactile/finger_pipeline.hpp"
#include "drivers/tactile/frame_codec.hpp"
#include "drivers/tactile/linear_calibration.hpp"

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <span>

using namespace palpa::tactile;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  auto counts = decode_frame(bytes);
  if (counts.ok()) {
    // A decoded frame re-encodes to the same bytes, and every count has 12 bits.
    auto frame = encode_frame(*counts);
    if (!frame.ok())
      std::abort();
    for (std::size_t i = 0; i < kFrameSize; ++i) {
      if ((*frame)[i] != data[i])
        std::abort();
    }
  } else if (size == kFrameSize && counts.error().code != FrameErrorCode::kHighNibble) {
    std::abort();
  }
  static const auto calibration = std::make_shared<LinearCalibration>(LinearMatrix::Constant(0.5));
  PipelineOptions options;
  options.bias_discard = 1;
  options.bias_average = 2;
  FingerPipeline pipeline(calibration, options);
  Wrench w;
  for (std::size_t at = 0; at + kFrameSize <= size; at += kFrameSize) {
    (void)pipeline.process(bytes.subspan(at, kFrameSize), w);
  }
  return 0;
}
