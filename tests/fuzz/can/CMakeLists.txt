# CAN framing of the WSG 50 byte stream (drivers/transport/can_framing.cpp, protocols.md §1.10),
# compiled here directly without the socket; seeded with WSG 50 frames (the examples of
# protocols.md §1.2.2, as in ../wsg50/corpus) cut into SocketCAN frames (corpus/).
palpa_add_fuzzer(NAME can_framing_fuzz
  SOURCES can_framing_fuzz.cpp ${PROJECT_SOURCE_DIR}/drivers/transport/can_framing.cpp
  LIBS palpa_common
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
if(TARGET can_framing_fuzz)
  target_include_directories(can_framing_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
endif()
