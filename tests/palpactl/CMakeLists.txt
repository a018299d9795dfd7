# palpactl: its JSON-RPC client (against the daemon's API server in process) and `model train` as a
# program (palpactl links the configuration, the store and estimation, not the daemon).
palpa_add_gtest(NAME palpactl_rpc_client_test SOURCES rpc_client_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/daemon/process.cpp ${PROJECT_SOURCE_DIR}/tools/palpactl/rpc_client.cpp
  LIBS palpa_daemon nlohmann_json::nlohmann_json)
palpa_add_gtest(NAME palpactl_model_train_test SOURCES model_train_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/daemon/process.cpp
  LIBS palpa_store palpa_estimation nlohmann_json::nlohmann_json Threads::Threads KIND integration)
if(TARGET palpactl_model_train_test)
  add_dependencies(palpactl_model_train_test palpactl)
endif()
# palpactl's numbers at the precision of their spread (a pure function).
palpa_add_gtest(NAME palpactl_spread_precision_test SOURCES spread_precision_test.cpp
  ${PROJECT_SOURCE_DIR}/tools/palpactl/spread_precision.cpp)
if(TARGET palpactl_spread_precision_test)
  target_include_directories(palpactl_spread_precision_test PRIVATE ${PROJECT_SOURCE_DIR})
endif()
# palpactl explore's live view on palpad's real notification order (pure: an ostream).
palpa_add_gtest(NAME palpactl_progress_view_test SOURCES progress_view_test.cpp
  ${PROJECT_SOURCE_DIR}/tools/palpactl/progress_view.cpp
  ${PROJECT_SOURCE_DIR}/tools/palpactl/spread_precision.cpp LIBS nlohmann_json::nlohmann_json)
if(TARGET palpactl_progress_view_test)
  target_include_directories(palpactl_progress_view_test PRIVATE ${PROJECT_SOURCE_DIR})
endif()
# palpactl report: the SVG writer alone, and the report's page on a shared trace and on hostile input.
palpa_add_gtest(NAME palpactl_svg_plot_test SOURCES svg_plot_test.cpp
  ${PROJECT_SOURCE_DIR}/tools/palpactl/svg_plot.cpp)
palpa_add_gtest(NAME palpactl_run_report_test SOURCES run_report_test.cpp
  ${PROJECT_SOURCE_DIR}/tools/palpactl/run_report.cpp ${PROJECT_SOURCE_DIR}/tools/palpactl/svg_plot.cpp
  ${PROJECT_SOURCE_DIR}/tools/palpactl/spread_precision.cpp
  LIBS palpa_estimation nlohmann_json::nlohmann_json)
foreach(t palpactl_svg_plot_test palpactl_run_report_test)
  if(TARGET ${t})
    target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR})
  endif()
endforeach()
# The report of a shared trace in headless Chromium (Debian's chromium, tools/packages.txt): the
# screenshot is not blank, the DOM holds every section. The screenshot stays in the build tree
# (the test prints its path). PALPA_SKIP_BROWSER=1 skips it (exit 77) where no browser can run.
if(PALPA_BUILD_TESTS AND TARGET palpactl)
  add_test(NAME palpactl_report_browser_test
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.py $<TARGET_FILE:palpactl>
                   ${PALPA_TEST_DATA_DIR}/traces/denkmit_m.palpa.s102.jsonl
                   ${CMAKE_CURRENT_BINARY_DIR}/report_browser
                   ${PROJECT_SOURCE_DIR}/tools/palpactl/run_report.hpp)
  set_tests_properties(palpactl_report_browser_test PROPERTIES
                       LABELS "integration;report" TIMEOUT 90 SKIP_RETURN_CODE 77)
endif()
# palpactl explore on a terminal, read off a tmux pane while it explores palpa-sim (issue 20 item
# 4): phases in order, lines rewritten in place, the running estimate, the summary. The captures
# stay in the build tree. Skipped (77) without tmux (tools/packages.txt installs it). "long": it holds
# palpa-sim's real-time rates at ×2, so it runs alone in the optimised build.
if(PALPA_BUILD_TESTS AND TARGET palpactl AND TARGET palpad AND TARGET palpa-sim)
  add_test(NAME palpactl_explore_screen_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/explore_screen_test.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/explore_screen)
  set_tests_properties(palpactl_explore_screen_test PROPERTIES
                       LABELS "integration;long" TIMEOUT 360 SKIP_RETURN_CODE 77)
endif()
# palpactl's pad calibration lines (status, calibrate pads): a pure function of palpad's JSON.
palpa_add_gtest(NAME palpactl_calibration_text_test SOURCES calibration_text_test.cpp
  ${PROJECT_SOURCE_DIR}/tools/palpactl/calibration_text.cpp LIBS nlohmann_json::nlohmann_json)
if(TARGET palpactl_calibration_text_test)
  target_include_directories(palpactl_calibration_text_test PRIVATE ${PROJECT_SOURCE_DIR})
endif()
