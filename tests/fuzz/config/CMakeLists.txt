# palpad's configuration loader (config/: yaml-cpp and the key table), loading from text, its
# sources compiled here directly (instrumented, so that the fuzzer sees their coverage); seeded with
# the shipped configurations (config/*.yaml, copied into corpus/).
file(GLOB palpa_config_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/*.cpp)
palpa_add_fuzzer(NAME config_fuzz
  SOURCES config_fuzz.cpp ${palpa_config_sources}
  # Eigen: keys.cpp checks limits.joint_speed_limit against robot/kinematics.hpp's rated speeds
  # (constants of a header that includes Eigen; nothing of palpa_robot is linked).
  LIBS palpa_common yaml-cpp Eigen3::Eigen
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  RUNS 5000)  # yaml-cpp under ASan + UBSan: about 60 runs/s on a busy 2-core machine
if(TARGET config_fuzz)
  target_include_directories(config_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(config_fuzz PRIVATE PALPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
