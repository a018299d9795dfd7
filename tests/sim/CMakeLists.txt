palpa_add_gtest(NAME sim_world_test
  SOURCES catalog_test.cpp contact_test.cpp slide_friction_test.cpp world_test.cpp realism_test.cpp adapter_test.cpp
    trace_recorder_test.cpp
  LIBS palpa_sim_world)
# The thesis baseline only on the thesis's poses, against palpa, on the realistic world (issue 19
# item 5): every catalog object recorded at test time with both pose sets.
palpa_add_gtest(NAME sim_thesis_baseline_test SOURCES thesis_baseline_test.cpp
  LIBS palpa_sim_world palpa_estimation TIMEOUT 900)
# The palpa-sim program as a process, against the project's own drivers and palpad --check-config.
palpa_add_gtest(NAME sim_program_test SOURCES program_test.cpp
  LIBS palpa_sim_world palpa_wsg50 palpa_tactile palpa_fri nlohmann_json::nlohmann_json yaml-cpp
  KIND integration TIMEOUT 120)
# It runs palpa-sim and palpad (--check-config) from the build tree.
if(TARGET sim_program_test AND TARGET palpa-sim)
  add_dependencies(sim_program_test palpa-sim)
endif()
# A trace recorded from the world against the shared trace of the same object (tests/data/traces).
palpa_add_gtest(NAME sim_trace_similarity_test SOURCES trace_similarity_test.cpp
  LIBS palpa_sim_world nlohmann_json::nlohmann_json)
# palpa-sim's FRI endpoints against a client making the KUKA SDK's socket calls.
palpa_add_gtest(NAME sim_fri_endpoints_test SOURCES fri_endpoints_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/daemon/process.cpp LIBS palpa_fri nlohmann_json::nlohmann_json KIND integration TIMEOUT 120)
if(TARGET sim_fri_endpoints_test AND TARGET palpa-sim)
  add_dependencies(sim_fri_endpoints_test palpa-sim)
endif()
# The lockstep input gate's rule (which tick serves a client's device input), on a fake controller.
palpa_add_gtest(NAME sim_lockstep_input_gate_test SOURCES lockstep_input_gate_test.cpp
  LIBS palpa_sim_fri)
# The WSG 50 emulator's clocks: timers on a stepped (world) clock.
palpa_add_gtest(NAME sim_clock_test SOURCES sim_clock_test.cpp LIBS palpa_sim_wsg50)
# The operator's hands on the world, their request lines and the control socket (in-process).
palpa_add_gtest(NAME sim_operator_test SOURCES operator_test.cpp
  LIBS palpa_sim_operator nlohmann_json::nlohmann_json)
# The palpa-sim program's operator: --control and `palpa-sim operator` against a running simulator.
palpa_add_gtest(NAME sim_operator_program_test SOURCES operator_program_test.cpp
  LIBS palpa_sim_operator nlohmann_json::nlohmann_json KIND integration TIMEOUT 120)
if(TARGET sim_operator_program_test AND TARGET palpa-sim)
  add_dependencies(sim_operator_program_test palpa-sim)
endif()
# palpa-sim's --gripper-transport and --finger-transport: palpad.yaml, endpoints.json, each link
# answered through the project's drivers.
palpa_add_gtest(NAME sim_transports_test SOURCES transports_test.cpp
  LIBS palpa_wsg50 palpa_tactile nlohmann_json::nlohmann_json yaml-cpp KIND integration TIMEOUT 120)
if(TARGET sim_transports_test AND TARGET palpa-sim)
  add_dependencies(sim_transports_test palpa-sim palpad)
endif()
# palpa's spreads against the truth on the realistic world, many seeds × every catalog object
# (tools/coverage/coverage_runs.hpp; issue 19 item 3).
palpa_add_gtest(NAME sim_coverage_test SOURCES coverage_test.cpp LIBS palpa_coverage LONG TIMEOUT 900)
# Recognition cross-validated on explorations of the realistic world (issue 19 item 4); the
# recogniser's code runs under the sanitizers in recognition_traces_test.
palpa_add_gtest(NAME sim_realistic_recognition_test SOURCES realistic_recognition_test.cpp
  LIBS palpa_sim_world palpa_estimation LONG TIMEOUT 300)
