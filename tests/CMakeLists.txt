# One folder per layer or device; each folder's CMakeLists.txt declares its tests with palpa_add_gtest
# (and palpa_add_fuzzer in the clang fuzz build).
file(GLOB palpa_test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS palpa_test_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
