# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Install locations (GNUInstallDirs) and the paths the installed programs look for at run time.
# With CMAKE_INSTALL_PREFIX=/usr (the Debian package) configs go to /etc/stewartd and the unit to
# /lib/systemd/system; with any other prefix everything stays under the prefix.
include(GNUInstallDirs)

# install() rules without a COMPONENT belong to the daemon package; the CMake package of the core
# library is the component `dev` (headers, static library, config files).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)

set(STEWART_CONFIG_DIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/stewartd)   # stewartd-*.yaml, rigs/
set(STEWART_DATA_DIR ${CMAKE_INSTALL_FULL_DATADIR}/stewartd)        # helper scripts of the tools
set(STEWART_DOC_DIR ${CMAKE_INSTALL_DATADIR}/doc/stewartd)
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(STEWART_SYSTEMD_UNIT_DIR /lib/systemd/system)
  set(STEWART_SYSUSERS_DIR /usr/lib/sysusers.d)
else()
  set(STEWART_SYSTEMD_UNIT_DIR ${CMAKE_INSTALL_PREFIX}/lib/systemd/system)
  set(STEWART_SYSUSERS_DIR ${CMAKE_INSTALL_PREFIX}/lib/sysusers.d)
endif()

# The tools' defaults (stewart-kin's rig file and plot script) point into the source tree for work in a
# build tree, or to the installed copies for a package.
option(STEWART_INSTALLED_TOOL_DEFAULTS "Tools default to the installed rig and scripts, not the source tree" OFF)
if(STEWART_INSTALLED_TOOL_DEFAULTS)
  set(STEWART_DEFAULT_RIG_FILE ${STEWART_CONFIG_DIR}/rigs/paper-rig.yaml)
  set(STEWART_PLOT_SCRIPT_FILE ${STEWART_DATA_DIR}/plot_workspace.py)
else()
  set(STEWART_DEFAULT_RIG_FILE ${PROJECT_SOURCE_DIR}/config/rigs/paper-rig.yaml)
  set(STEWART_PLOT_SCRIPT_FILE ${PROJECT_SOURCE_DIR}/tools/plot/plot_workspace.py)
endif()
