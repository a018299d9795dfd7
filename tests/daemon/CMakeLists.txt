# palpad: configuration, JSON-RPC dispatch, the daemon as a process (socket API, signals, systemd
# notifications, palpactl against it), and the systemd units.
palpa_add_gtest(NAME daemon_json_rpc_test SOURCES json_rpc_test.cpp LIBS palpa_daemon)
# The socket's own thread: methods on the io thread, reads and writes beside it (in-process server).
palpa_add_gtest(NAME daemon_api_socket_thread_test SOURCES api_socket_thread_test.cpp process.cpp
  LIBS palpa_daemon nlohmann_json::nlohmann_json)
palpa_add_gtest(NAME daemon_palpad_test SOURCES palpad_test.cpp process.cpp LIBS palpa_daemon nlohmann_json::nlohmann_json
  KIND integration)
palpa_add_gtest(NAME daemon_systemd_units_test SOURCES systemd_units_test.cpp process.cpp LIBS palpa_daemon
  KIND integration)
# Roles, the abort slot, answer/batch bounds and the idle timeout, with an observer that is really
# `nobody` (needs root; skipped otherwise).
palpa_add_gtest(NAME daemon_socket_roles_test SOURCES socket_roles_test.cpp process.cpp
  LIBS palpa_daemon nlohmann_json::nlohmann_json KIND integration)
if(PALPA_BUILD_TESTS)
  add_dependencies(daemon_socket_roles_test palpad)
  # These run the real programs.
  add_dependencies(daemon_palpad_test palpad palpactl)
  add_dependencies(daemon_systemd_units_test palpad)
endif()
# Recognition in palpad: the recognition.model key, `recognize`, the run result's recognition, and
# palpactl model train --db.
palpa_add_gtest(NAME daemon_recognition_test SOURCES recognition_test.cpp process.cpp
  LIBS palpa_daemon nlohmann_json::nlohmann_json KIND integration)
if(PALPA_BUILD_TESTS)
  add_dependencies(daemon_recognition_test palpad palpactl)
endif()
# palpactl ack-fault: the WSG 50 emulator in FAST STOP, in the test's process, and palpad against it.
palpa_add_gtest(NAME daemon_gripper_ack_test SOURCES gripper_ack_test.cpp process.cpp
  LIBS palpa_daemon palpa_sim_wsg50 nlohmann_json::nlohmann_json KIND integration)
if(TARGET daemon_gripper_ack_test)
  add_dependencies(daemon_gripper_ack_test palpad palpactl)
endif()
# gripper.force_limit and soft limits set on connect and read back: the WSG 50 emulator in the
# test's process, palpad against it.
palpa_add_gtest(NAME daemon_gripper_limits_test SOURCES gripper_limits_test.cpp process.cpp
  LIBS palpa_daemon palpa_sim_wsg50 nlohmann_json::nlohmann_json KIND integration)
if(TARGET daemon_gripper_limits_test)
  add_dependencies(daemon_gripper_limits_test palpad palpactl)
endif()
palpa_add_gtest(NAME daemon_run_result_test SOURCES run_result_test.cpp LIBS palpa_daemon)
# The cell's FRI hook that paces the fingertips, against the fingertip emulator on a pty.
palpa_add_gtest(NAME daemon_cycle_pacer_test SOURCES cycle_pacer_test.cpp
  LIBS palpa_daemon palpa_sim_tactile palpa_sim_wsg50)
# The pad calibration workflow (issue 17): which pad a run uses, the rigidity judgement, the note
# and status shapes (pure); and `palpactl calibrate pads` against palpa-sim (one calibration and
# one short run per cell, in real time: "long", alone in the optimised build).
palpa_add_gtest(NAME daemon_pad_calibration_test SOURCES pad_calibration_test.cpp
  ${PROJECT_SOURCE_DIR}/daemon/exploration/pad_calibration.cpp
  LIBS palpa_config palpa_store palpa_estimation nlohmann_json::nlohmann_json)
if(TARGET daemon_pad_calibration_test)
  target_include_directories(daemon_pad_calibration_test PRIVATE ${PROJECT_SOURCE_DIR})
endif()
if(TARGET palpa-sim)
  palpa_add_gtest(NAME daemon_pad_calibration_sim_test
    SOURCES pad_calibration_sim_test.cpp process.cpp
    LIBS palpa_common nlohmann_json::nlohmann_json Threads::Threads
    KIND integration LONG TIMEOUT 600)
  if(TARGET daemon_pad_calibration_sim_test)
    target_include_directories(daemon_pad_calibration_sim_test PRIVATE ${PROJECT_SOURCE_DIR})
    add_dependencies(daemon_pad_calibration_sim_test palpad palpactl palpa-sim)
  endif()
endif()
