# Fingertip frame decoder (with the processing chain behind it) and calibration file readers.
set(tactile_dir ${PROJECT_SOURCE_DIR}/drivers/tactile)
palpa_add_fuzzer(NAME tactile_frame_fuzzer
  SOURCES frame_fuzzer.cpp ${tactile_dir}/frame_codec.cpp ${tactile_dir}/finger_pipeline.cpp
          ${tactile_dir}/bias_remover.cpp ${tactile_dir}/logic_filter.cpp
  LIBS palpa_common Eigen3::Eigen
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/frame)
palpa_add_fuzzer(NAME tactile_network_fuzzer
  SOURCES network_fuzzer.cpp ${tactile_dir}/network_calibration.cpp
          ${tactile_dir}/linear_calibration.cpp ${tactile_dir}/number_reader.cpp
  LIBS palpa_common Eigen3::Eigen
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/network)
foreach(fuzzer tactile_frame_fuzzer tactile_network_fuzzer)
  if(TARGET ${fuzzer})
    target_include_directories(${fuzzer} PRIVATE ${PROJECT_SOURCE_DIR})
  endif()
endforeach()
