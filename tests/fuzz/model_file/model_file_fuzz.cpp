// libFuzzer target: the recognition model file reader (Recognizer::load, model_file.cpp) and the
// tree walk of what it accepts. The reader takes a path, so each input is written to a file of this
// process first. Any file gives a model or an error naming the file, never a crash, an exception or
// a hang; a model it gives recognises an exploration (the walk stays inside the trees and ends).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "estimation/recognition/recognizer.hpp"

using namespace palpa::recognition;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = (std::filesystem::temp_directory_path() /
                                   ("palpa_model_fuzz_" + std::to_string(::getpid()) + ".json"))
                                      .string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  auto model = Recognizer::load(path);
  if (!model) {
    if (model.error().message.find(path) == std::string::npos) {
      std::abort();  // the error names the file
    }
    return 0;
  }
  Features f;
  f.mass = Measured{0.25, 0.001};
  f.stiffness = Measured{3000.0, 30.0};
  f.mu_s = Measured{0.6, 0.01};
  f.mu_k = Measured{0.45, 0.01};
  auto r = model->recognize(f);
  if (!r || r->candidates.empty()) {
    std::abort();  // a loaded model always answers
  }
  return 0;
}
