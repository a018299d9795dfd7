# Every dependency comes from a Debian 12 package (tools/bootstrap installs them); nothing is
# downloaded at build time.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)             # libeigen3-dev
find_package(nlohmann_json 3.11 REQUIRED)               # nlohmann-json3-dev
find_package(Boost 1.74 REQUIRED)                       # libboost-dev (Asio is header-only)
find_package(nanopb REQUIRED CONFIG)                    # libnanopb-dev, nanopb (generator)
find_package(OpenCVml REQUIRED)                         # libopencv-ml-dev (cmake/FindOpenCVml.cmake)
# spdlog and yaml-cpp also in the fuzz-only configure: the configuration loader's and the JSON-RPC
# path's fuzzers need them (tests/fuzz/config, tests/fuzz/json_rpc).
find_package(spdlog 1.10 REQUIRED)                      # libspdlog-dev
find_package(yaml-cpp 0.7 REQUIRED)                     # libyaml-cpp-dev
if(NOT PALPA_FUZZ_ONLY)
  find_package(CLI11 2.1 REQUIRED)                      # libcli11-dev
  find_package(SQLite3 3.40 REQUIRED)                   # libsqlite3-dev
  pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)   # libsystemd-dev
  pkg_check_modules(LIBPCAP REQUIRED IMPORTED_TARGET libpcap)         # libpcap-dev
endif()
if(PALPA_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED)                     # libgtest-dev, libgmock-dev
endif()
if(PALPA_BUILD_BENCH AND NOT PALPA_FUZZ_ONLY)
  find_package(benchmark 1.7 REQUIRED)                  # libbenchmark-dev
endif()
find_program(NANOPB_GENERATOR nanopb_generator.py REQUIRED)   # Debian's nanopb package
