# The JSON-RPC request path: a line → parse → dispatch (daemon/json_rpc.cpp, the real
# MethodRegistry) → the parameter checks of the exploration methods (daemon/exploration/rpc_params.cpp),
# compiled here directly with a fake service whose methods only validate; without the daemon.
# Seeded with the requests palpactl sends (tools/palpactl, docs/interfaces.md; corpus/).
palpa_add_fuzzer(NAME json_rpc_fuzz
  SOURCES json_rpc_fuzz.cpp
          ${PROJECT_SOURCE_DIR}/daemon/json_rpc.cpp
          ${PROJECT_SOURCE_DIR}/daemon/exploration/rpc_params.cpp
  LIBS palpa_asio Eigen3::Eigen spdlog::spdlog nlohmann_json::nlohmann_json
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  RUNS 5000)  # short: tools/test's budget; the 10^6-run checks are by hand
if(TARGET json_rpc_fuzz)
  target_include_directories(json_rpc_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
endif()
