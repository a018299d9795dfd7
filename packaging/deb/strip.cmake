# CPack's pre-build script (CPACK_PRE_BUILD_SCRIPTS, cmake/Packaging.cmake): strips the staged
# programs as Debian's dh_strip does — debugging symbols and the .comment and .note sections —
# before CPack packs the staging folder. A plain `cmake --install` is left unstripped.
foreach(program palpad palpactl palpa-sim)
  file(GLOB_RECURSE staged "${CPACK_TEMPORARY_INSTALL_DIRECTORY}/*/bin/${program}")
  if(NOT staged)
    message(FATAL_ERROR "strip.cmake: ${program} is not staged in ${CPACK_TEMPORARY_INSTALL_DIRECTORY}")
  endif()
  foreach(file IN LISTS staged)
    execute_process(COMMAND strip --remove-section=.comment --remove-section=.note --strip-unneeded
                            "${file}"
                    RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "strip.cmake: strip ${file} failed (${rc})")
    endif()
  endforeach()
endforeach()
