# What `cmake --install` puts where, and the Debian package of it (`cmake --build --preset release
# --target package`: CPack's DEB generator writes palpa_<version>_<arch>.deb in the build folder).
# The files that only the package has (maintainer scripts, conffiles, copyright, changelog) are in
# packaging/deb/; the man page sources (scdoc) in packaging/man/; the completions in
# packaging/completions/. tests/packaging/ checks the package (lintian, contents, the unpacked
# units and configuration) and the completions against palpactl --help.
#
# Destinations are relative to the prefix (the package's is /usr) except palpad's configuration,
# which is /etc/palpa/palpad.yaml whatever the prefix: the unit, palpactl (`model train --db`) and
# the man pages name that path. systemd, sysusers and tmpfiles also read /usr/local/lib/..., so a
# `cmake --install` into /usr/local works too (the unit's ExecStart names /usr/bin/palpad: README,
# "From source").
if(PALPA_FUZZ_ONLY)
  return()
endif()
include(GNUInstallDirs)

set(PALPA_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/palpa)
set(PALPA_DOC_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/doc/palpa)
set(PALPA_CONFIG_INSTALL_DIR /etc/palpa)

# palpad is in bin, not sbin: users run it too (`palpad --check-config`, `palpad --replay`), and the
# unit names /usr/bin/palpad.
install(TARGETS palpad palpactl palpa-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Bound at start (Debian's hardening, lintian hardening-no-bindnow): no lazy symbol lookup runs
# later, in palpad's FRI cycle or palpa-sim's emulators. Linking only; the objects are the same.
foreach(program palpad palpactl palpa-sim)
  target_link_options(${program} PRIVATE LINKER:-z,now)
endforeach()

# palpa-sim's default starting configuration is the data folder's sim.yaml when it runs from the
# installed bin folder (tools/sim/main.cpp); from the build tree, the source tree's config/sim.yaml.
file(RELATIVE_PATH palpa_sim_installed_config
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${PALPA_DATA_INSTALL_DIR}/sim.yaml)
target_compile_definitions(palpa-sim PRIVATE
  PALPA_SIM_INSTALLED_CONFIG="${palpa_sim_installed_config}")

install(FILES systemd/palpad.service systemd/palpad.socket
        DESTINATION lib/systemd/system)  # not LIBDIR: never multiarch
install(FILES systemd/palpa.sysusers.conf DESTINATION lib/sysusers.d RENAME palpa.conf)
install(FILES systemd/palpa.tmpfiles.conf DESTINATION lib/tmpfiles.d RENAME palpa.conf)

# A `cmake --install` over an edited /etc/palpa/palpad.yaml keeps it (dpkg does the same for the
# package's conffile); CPack's staging folder never has one, so the package always ships it.
install(CODE "
  if(EXISTS \"\$ENV{DESTDIR}${PALPA_CONFIG_INSTALL_DIR}/palpad.yaml\")
    message(STATUS \"Kept: \$ENV{DESTDIR}${PALPA_CONFIG_INSTALL_DIR}/palpad.yaml\")
  else()
    file(INSTALL DESTINATION \"${PALPA_CONFIG_INSTALL_DIR}\" TYPE FILE
         FILES \"${PROJECT_SOURCE_DIR}/config/palpad.yaml\")
  endif()")
# The simulator's world and calibrations: sim.yaml resolves fingers/sim1, fingers/sim2 beside it.
install(FILES config/catalog.yaml config/sim.yaml DESTINATION ${PALPA_DATA_INSTALL_DIR})
install(DIRECTORY config/fingers/sim1 config/fingers/sim2
        DESTINATION ${PALPA_DATA_INSTALL_DIR}/fingers)

install(FILES packaging/completions/palpactl.bash
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME palpactl)
install(FILES packaging/completions/_palpactl DESTINATION ${CMAKE_INSTALL_DATADIR}/zsh/vendor-completions)

# The units' Documentation= names README.md here.
install(FILES README.md packaging/deb/copyright DESTINATION ${PALPA_DOC_INSTALL_DIR})
install(FILES packaging/deb/lintian-overrides DESTINATION ${CMAKE_INSTALL_DATADIR}/lintian/overrides
        RENAME palpa)

# Man pages and the changelog, compressed as Debian wants them (gzip -9n: no name, no time stamp).
set(palpa_pkg_dir ${PROJECT_BINARY_DIR}/packaging)
find_program(PALPA_SCDOC scdoc)
find_program(PALPA_GZIP gzip REQUIRED)
set(palpa_generated)
if(PALPA_SCDOC)
  foreach(page palpad.8 palpactl.1 palpa-sim.1)
    string(REGEX REPLACE "^.*\\.([0-9])$" "\\1" section ${page})
    set(src ${PROJECT_SOURCE_DIR}/packaging/man/${page}.scd)
    set(out ${palpa_pkg_dir}/man/${page})
    add_custom_command(OUTPUT ${out}.gz
      COMMAND ${CMAKE_COMMAND} -E make_directory ${palpa_pkg_dir}/man
      COMMAND sh -c "'${PALPA_SCDOC}' < '${src}' > '${out}'"
      COMMAND ${PALPA_GZIP} -9n -f -k ${out}
      DEPENDS ${src} VERBATIM
      COMMENT "scdoc: man page ${page}")
    list(APPEND palpa_generated ${out}.gz)
    install(FILES ${out}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
  endforeach()
else()
  message(STATUS "scdoc not found (Debian package scdoc): no man pages are built or installed")
endif()
add_custom_command(OUTPUT ${palpa_pkg_dir}/changelog.gz
  COMMAND ${CMAKE_COMMAND} -E make_directory ${palpa_pkg_dir}
  COMMAND sh -c "'${PALPA_GZIP}' -9n -c '${PROJECT_SOURCE_DIR}/packaging/deb/changelog' > '${palpa_pkg_dir}/changelog.gz'"
  DEPENDS ${PROJECT_SOURCE_DIR}/packaging/deb/changelog VERBATIM
  COMMENT "gzip: changelog")
list(APPEND palpa_generated ${palpa_pkg_dir}/changelog.gz)
add_custom_target(palpa_packaging_files ALL DEPENDS ${palpa_generated})
install(FILES ${palpa_pkg_dir}/changelog.gz DESTINATION ${PALPA_DOC_INSTALL_DIR})

# The changelog's newest entry is the package's version (lintian: latest-changelog-entry-...).
file(STRINGS ${PROJECT_SOURCE_DIR}/packaging/deb/changelog palpa_changelog_top LIMIT_COUNT 1)
if(NOT palpa_changelog_top MATCHES "^palpa \\(${PROJECT_VERSION}\\) ")
  message(FATAL_ERROR "packaging/deb/changelog: the newest entry must be palpa (${PROJECT_VERSION}), "
                      "the project() version; it is: ${palpa_changelog_top}")
endif()

# The Debian package.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME palpa)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PRE_BUILD_SCRIPTS ${PROJECT_SOURCE_DIR}/packaging/deb/strip.cmake)  # as dh_strip
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # palpa_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)   # Depends: from dpkg-shlibdeps
# postinst calls systemd-sysusers and systemd-tmpfiles (systemd, or their standalone packages).
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "systemd | systemd-standalone-sysusers | systemd-sysusers, systemd | systemd-standalone-tmpfiles | systemd-tmpfiles")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(PALPA_PACKAGE_MAINTAINER "palpa maintainers <maintainers@users.noreply.palpa.example>"
    CACHE STRING "The Debian package's Maintainer field")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${PALPA_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_CONTACT "${PALPA_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "tactile exploration daemon for a KUKA iiwa and WSG 50 cell")
# The extended description; CPack puts the summary above it as the synopsis.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "palpad drives a KUKA LBR iiwa over FRI, a Weiss WSG 50 gripper and two
fingertip force/torque sensors through a tactile exploration of a grasped
object, and estimates its mass, centre of mass, stiffness and friction, then
recognises it. It runs under systemd with a JSON-RPC socket API; palpactl
drives it and holds the offline tools (estimate, model, recognize); palpa-sim
simulates the whole cell on loopback with the real wire protocols.")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/packaging/deb/postinst
    ${PROJECT_SOURCE_DIR}/packaging/deb/prerm
    ${PROJECT_SOURCE_DIR}/packaging/deb/postrm
    ${PROJECT_SOURCE_DIR}/packaging/deb/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS
    OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
include(CPack)
