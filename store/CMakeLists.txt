# The run store: explorations, their samples, events and estimates in one SQLite database
# (docs/store.md). palpad writes it; palpactl reads it (model train --db) without the daemon.
palpa_add_component(NAME palpa_store DIR ${CMAKE_CURRENT_SOURCE_DIR}
  LINKS palpa_common palpa_estimation SQLite::SQLite3 nlohmann_json::nlohmann_json Threads::Threads)
