# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.25)
project(stewartd VERSION 0.1.0 DESCRIPTION "Motion controller for electric-cylinder Stewart platforms" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(STEWART_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(STEWART_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(STEWART_BUILD_TESTS "Build the GoogleTest suites" ON)
option(STEWART_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(STEWART_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
set(STEWART_PROPERTY_SCALE 1.0 CACHE STRING "Multiplier on the random-case counts of property tests (ASan builds use less)")

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(StewartOptions)   # stewart::warnings, sanitizers
include(StewartInstallDirs)   # install locations, run-time paths of installed programs

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD IMPORTED_TARGET libsystemd)

if(STEWART_BUILD_TESTS)
  enable_testing()   # before the layers, so tools/ may register tests of their own
endif()

# Layers, bottom up: core (kinematics, workspace, planner; no I/O) -> hal (CAN, CANopen, simulated
# drives) -> daemon (+ inputs: UDP packet decoders) -> tools. Tests and benchmarks sit beside them.
add_subdirectory(src)
add_subdirectory(hal)
add_subdirectory(src/daemon)
add_subdirectory(src/inputs)
add_subdirectory(tools)

if(STEWART_BUILD_TESTS)
  add_subdirectory(tests)
endif()

include(StewartInstall)   # install rules, the CMake package stewart::core, the Debian package (CPack)
