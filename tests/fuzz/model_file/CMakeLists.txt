# The recognition model file reader (estimation/recognition/model_file.cpp, Recognizer::load:
# cv::FileStorage YAML with palpa's metadata and the OpenCV forest; docs/recognition.md), compiled
# here directly with the recognizer it fills. Seeded with a model that tests/recognition/model_file_test.cpp saves, cut to its
# first one and two trees (corpus/).
palpa_add_fuzzer(NAME model_file_fuzz
  SOURCES model_file_fuzz.cpp
          ${PROJECT_SOURCE_DIR}/estimation/recognition/model_file.cpp
          ${PROJECT_SOURCE_DIR}/estimation/recognition/recognizer.cpp
          ${PROJECT_SOURCE_DIR}/estimation/recognition/chi_squared.cpp
          ${PROJECT_SOURCE_DIR}/estimation/recognition/features.cpp
  LIBS palpa_common Eigen3::Eigen nlohmann_json::nlohmann_json OpenCV::ml
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  # The seeds only (libFuzzer counts their runs first): mutating finds the OpenCV hang below within
  # hundreds of runs, which would make every tools/test a coin toss until it is fixed.
  RUNS 1
  MAX_LEN 16384)
if(TARGET model_file_fuzz)
  target_include_directories(model_file_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
endif()
# hang/filestorage_open_spins.yaml (found by this fuzzer, not in the corpus: unfixed): OpenCV 4.6's
# cv::FileStorage YAML parser spins inside FileStorage::Impl::open on it (minutes, no end seen);
# Recognizer::load calls it first, before any check of palpa's. Reproduce with
# `model_file_fuzz -timeout=15 hang/filestorage_open_spins.yaml`.
