# The recognition model file reader (estimation/recognition/model_file.cpp, Recognizer::load: the
# version-2 JSON with palpa's metadata and palpa's own trees; docs/recognition.md) and the tree walk
# of a model it accepts (forest.cpp), compiled here directly with the recognizer it fills. OpenCV is
# linked for training's code in recognizer.cpp only: no OpenCV parser is reached from a file.
# Seeded with a model that tests/recognition/model_file_test.cpp saves, cut to its first one and two
# trees (corpus/).
palpa_add_fuzzer(NAME model_file_fuzz
  SOURCES model_file_fuzz.cpp
          ${PROJECT_SOURCE_DIR}/estimation/recognition/model_file.cpp
          ${PROJECT_SOURCE_DIR}/estimation/recognition/forest.cpp
          ${PROJECT_SOURCE_DIR}/estimation/recognition/recognizer.cpp
          ${PROJECT_SOURCE_DIR}/estimation/recognition/chi_squared.cpp
          ${PROJECT_SOURCE_DIR}/estimation/recognition/features.cpp
  LIBS palpa_common Eigen3::Eigen nlohmann_json::nlohmann_json OpenCV::ml
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  RUNS 5000  # short: tools/test's budget; the 10^6-run checks are by hand
  MAX_LEN 16384)
if(TARGET model_file_fuzz)
  target_include_directories(model_file_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
endif()
# hang/: version-1 files (YAML) on which OpenCV 4.6's cv::FileStorage parser, which read version 1,
# spins forever inside FileStorage::Impl::open; this fuzzer found them. Version 2 reads no YAML:
# tests/recognition/model_file_test.cpp (VersionOneIsRefusedUnparsed) loads both and expects them
# refused at once, unparsed, with the message to train the model again.
