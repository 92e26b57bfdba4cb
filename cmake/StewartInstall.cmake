# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Install rules (locations: StewartInstallDirs.cmake).
#   component runtime: what a rig needs (daemon, client, rig tools, configs, unit, sysusers entry, docs,
#                      man pages); the Debian package stewartd (StewartDebian.cmake)
#   component dev:     the core library as the CMake package `stewart` (find_package(stewart) ->
#                      stewart::core), for programs that plan offline (examples/plan_move)
include(CMakePackageConfigHelpers)

# ---- runtime ----
# stewartd (sbin) and stewartctl (bin) install themselves next to their targets. The rig tools: checking
# a rig file and writing its workspace map (stewart-kin), planning a target file offline before it runs
# on the platform (stewart-plan), and simulated drives on a CAN interface to commission the bus and the
# daemon without the cylinders (stewart-drivesim).
install(TARGETS stewart-kin stewart-plan stewart-drivesim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/plot/plot_workspace.py DESTINATION ${STEWART_DATA_DIR})

install(FILES ${PROJECT_SOURCE_DIR}/config/stewartd-canopen.yaml ${PROJECT_SOURCE_DIR}/config/stewartd-virtual.yaml
        DESTINATION ${STEWART_CONFIG_DIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/rigs/ DESTINATION ${STEWART_CONFIG_DIR}/rigs
        FILES_MATCHING PATTERN "*.yaml")

# The unit names the package's paths (/usr/sbin/stewartd); another prefix gets its own.
file(READ ${PROJECT_SOURCE_DIR}/systemd/stewartd.service unit)
string(REPLACE "/usr/sbin/" "${CMAKE_INSTALL_FULL_SBINDIR}/" unit "${unit}")
string(REPLACE "/etc/stewartd/" "${STEWART_CONFIG_DIR}/" unit "${unit}")
string(REPLACE "/usr/share/doc/stewartd/" "${CMAKE_INSTALL_FULL_DATADIR}/doc/stewartd/" unit "${unit}")
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/packaging/stewartd.service CONTENT "${unit}" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/systemd/stewartd.service)
install(FILES ${PROJECT_BINARY_DIR}/packaging/stewartd.service DESTINATION ${STEWART_SYSTEMD_UNIT_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/packaging/sysusers.d/stewartd.conf DESTINATION ${STEWART_SYSUSERS_DIR})

# Man pages, compressed as Debian wants them: stewartd(8) and stewartctl(1) are written by hand
# (packaging/man); the rig tools' pages are generated from their --help by help2man. Off by default:
# help2man runs the built tools, which a sanitizer or fuzzer build should not do for every build.
option(STEWART_BUILD_MAN_PAGES "Build and install the man pages (the Debian package does)" OFF)
if(STEWART_BUILD_MAN_PAGES)
  set(man_pages)
  foreach(page stewartd.8 stewartctl.1)
    configure_file(${PROJECT_SOURCE_DIR}/packaging/man/${page} ${PROJECT_BINARY_DIR}/man/${page} @ONLY)   # version
    add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/man/${page}.gz
      COMMAND gzip -9nc ${PROJECT_BINARY_DIR}/man/${page} > ${PROJECT_BINARY_DIR}/man/${page}.gz
      DEPENDS ${PROJECT_BINARY_DIR}/man/${page} VERBATIM)
    list(APPEND man_pages ${PROJECT_BINARY_DIR}/man/${page}.gz)
  endforeach()
  find_program(STEWART_HELP2MAN help2man REQUIRED)   # tools/install-deps.sh installs it
  foreach(tool_and_name
          "stewart-kin|leg lengths, stroke, kappa and workspace level of poses, workspace map files"
          "stewart-plan|run the stewartd planner offline over a target file"
          "stewart-drivesim|six simulated CiA 402 drives on a SocketCAN interface"
          "stewart-udp-send|replay poses or axis values over UDP in a configured motion-software format")
    string(REPLACE "|" ";" parts "${tool_and_name}")
    list(GET parts 0 tool)
    list(GET parts 1 summary)
    add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/man/${tool}.1.gz
      COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/man
      COMMAND ${STEWART_HELP2MAN} --no-info --no-discard-stderr --version-string=${PROJECT_VERSION}
              --name=${summary} --section=1 --output=${PROJECT_BINARY_DIR}/man/${tool}.1 $<TARGET_FILE:${tool}>
      COMMAND gzip -9nf ${PROJECT_BINARY_DIR}/man/${tool}.1
      DEPENDS ${tool} VERBATIM)
    list(APPEND man_pages ${PROJECT_BINARY_DIR}/man/${tool}.1.gz)
  endforeach()
  add_custom_target(stewart_man_pages ALL DEPENDS ${man_pages})
  foreach(page IN LISTS man_pages)
    string(REGEX MATCH "[0-9]\\.gz$" section "${page}")
    string(SUBSTRING "${section}" 0 1 section)
    install(FILES ${page} DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
  endforeach()
endif()

install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/packaging/copyright DESTINATION ${STEWART_DOC_DIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${STEWART_DOC_DIR} FILES_MATCHING PATTERN "*.md")
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/packaging/changelog.gz
  COMMAND gzip -9nc ${PROJECT_SOURCE_DIR}/packaging/changelog > ${PROJECT_BINARY_DIR}/packaging/changelog.gz
  DEPENDS ${PROJECT_SOURCE_DIR}/packaging/changelog VERBATIM)
add_custom_target(stewart_changelog ALL DEPENDS ${PROJECT_BINARY_DIR}/packaging/changelog.gz)
install(FILES ${PROJECT_BINARY_DIR}/packaging/changelog.gz DESTINATION ${STEWART_DOC_DIR})

# ---- dev: the CMake package `stewart` ----
install(TARGETS stewart_core EXPORT stewartTargets COMPONENT dev
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/stewart DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
set(stewart_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/stewart)
install(EXPORT stewartTargets NAMESPACE stewart:: DESTINATION ${stewart_cmake_dir} COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/stewartConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/stewartConfig.cmake INSTALL_DESTINATION ${stewart_cmake_dir})
# 0.x: a minor version may change the API, so only the same minor version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/stewartConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/stewartConfig.cmake ${PROJECT_BINARY_DIR}/cmake/stewartConfigVersion.cmake
        DESTINATION ${stewart_cmake_dir} COMPONENT dev)

include(StewartDebian)
