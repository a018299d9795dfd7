# palpa_add_component(NAME target DIR folder LINKS ...): a static library from the .cpp files of one
# folder (recursively, main.cpp excluded), or an interface target while the folder has none. Each
# device and emulator is its own component so that one can be built and tested alone.
function(palpa_add_component)
  cmake_parse_arguments(C "" "NAME;DIR" "LINKS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${C_DIR}/*.cpp ${C_DIR}/*.c)
  list(FILTER sources EXCLUDE REGEX ".*/main\\.cpp$")
  if(sources)
    add_library(${C_NAME} STATIC ${sources})
    set(scope PUBLIC)
  else()
    add_library(${C_NAME} INTERFACE)
    set(scope INTERFACE)
  endif()
  target_include_directories(${C_NAME} ${scope} ${PROJECT_SOURCE_DIR})
  target_link_libraries(${C_NAME} ${scope} ${C_LINKS})
endfunction()
