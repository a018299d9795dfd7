# libFuzzer targets, one folder per codec or file reader (tests/fuzz/<area>/CMakeLists.txt with
# palpa_add_fuzzer). Built by the clang fuzz preset; each runs briefly in ctest, seeded from a corpus.
file(GLOB palpa_fuzz_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS palpa_fuzz_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
