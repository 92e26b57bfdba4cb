# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# The Debian package `stewartd` (component runtime), built by `cpack -G DEB` in a build tree configured
# with CMAKE_INSTALL_PREFIX=/usr; tools/build-deb.sh does that with Debian's hardening flags.
# What it holds and how a rig is installed and upgraded: docs/packaging.md.
set(STEWART_PACKAGE_MAINTAINER "stewartd maintainers <stewartd@example.org>" CACHE STRING
    "Maintainer field of the Debian package (name <address>)")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME stewartd)
set(CPACK_PACKAGE_VENDOR stewartd)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "${STEWART_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime)
set(CPACK_COMPONENTS_GROUPING ONE_PER_GROUP)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME stewartd)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)   # Depends from the binaries' shared libraries (dpkg-shlibdeps)
# systemd-sysusers creates the user in postinst; python3 runs the plot script of stewart-kin --map-slice
# (which also needs matplotlib, suggested).
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd, python3")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-matplotlib, can-utils")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# The summary line, then the extended description (CPack indents it for the control file).
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "motion controller for electric-cylinder Stewart platforms")
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION "stewartd runs an online trajectory planner for 6-6 Stewart platforms
(hexapods) in a 500 Hz loop and drives the six cylinders through CiA 402
servo drives over CANopen on SocketCAN, or through simulated drives. Targets
(moves, pose streams) arrive as newline-delimited JSON on a local Unix socket.

This package holds the daemon with its systemd unit and configuration, the
client stewartctl, and the rig tools stewart-kin (kinematics and workspace),
stewart-plan (the planner offline) and stewart-drivesim (simulated drives on a
CAN interface). The service is neither enabled nor started on installation.")

# Maintainer scripts and the conffile list (every file under /etc/stewartd).
set(conffiles "")
foreach(file stewartd-canopen.yaml stewartd-virtual.yaml)
  string(APPEND conffiles "${STEWART_CONFIG_DIR}/${file}\n")
endforeach()
file(GLOB rig_files RELATIVE ${PROJECT_SOURCE_DIR}/config/rigs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/rigs/*.yaml)
list(SORT rig_files)
foreach(file IN LISTS rig_files)
  string(APPEND conffiles "${STEWART_CONFIG_DIR}/rigs/${file}\n")
endforeach()
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/packaging/deb/conffiles CONTENT "${conffiles}")
set(control_extra ${PROJECT_BINARY_DIR}/packaging/deb/conffiles)
foreach(script postinst prerm postrm)
  configure_file(${PROJECT_SOURCE_DIR}/packaging/deb/${script} ${PROJECT_BINARY_DIR}/packaging/deb/${script} @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  list(APPEND control_extra ${PROJECT_BINARY_DIR}/packaging/deb/${script})
endforeach()
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA "${control_extra}")

include(CPack)
