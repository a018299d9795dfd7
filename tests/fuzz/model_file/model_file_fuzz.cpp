// libFuzzer target: the recognition model file reader (Recognizer::load, model_file.cpp). The
// reader takes a path (cv::FileStorage reads the file itself), so each input is written to a file
// of this process first. Any file gives a model or an error naming the file, never a crash or an
// exception (OpenCV's included).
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
                                   ("palpa_model_fuzz_" + std::to_string(::getpid()) + ".yaml"))
                                      .string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  auto model = Recognizer::load(path);
  if (!model && model.error().message.find(path) == std::string::npos) {
    std::abort();  // the error names the file
  }
  return 0;
}
