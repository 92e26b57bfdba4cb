# libFuzzer targets where bytes come from outside: the request parser, the config loaders, the UDP input
# decoders, CAN frames into the CANopen master, the candump log reader. Built only with
# -DSTEWART_BUILD_FUZZERS=ON and clang (tools/run-tests.sh: CXX=clang++, target fuzz_targets); ctest
# label "fuzz" runs each for a bounded number of executions on a copy of the corpus in corpus/.
if(NOT STEWART_BUILD_FUZZERS)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STEWART_BUILD_FUZZERS needs clang (libFuzzer): configure with CXX=clang++")
endif()

set(STEWART_FUZZ_RUNS 20000 CACHE STRING "Executions per fuzz target in ctest")
# The sanitizers beside libFuzzer. CI keeps ASan + UBSan; the long runs (10^7 executions per target) use
# a second build with -DSTEWART_FUZZ_SANITIZERS=undefined, 2-3x faster, and then replay the grown corpus
# in the ASan build (docs/daemon.md, "Tests").
set(STEWART_FUZZ_SANITIZERS "address,undefined" CACHE STRING "Sanitizers beside libFuzzer (comma list)")
set(fuzz_flags -fsanitize=fuzzer,${STEWART_FUZZ_SANITIZERS} -fno-omit-frame-pointer)
add_custom_target(fuzz_targets)

# The code under test is compiled into each fuzzer with coverage instrumentation.
set(fuzz_request_parser_sources ${PROJECT_SOURCE_DIR}/src/daemon/protocol.cpp)
file(GLOB fuzz_config_loader_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/config/*.cpp
  ${PROJECT_SOURCE_DIR}/src/kinematics/*.cpp)
list(APPEND fuzz_config_loader_sources ${PROJECT_SOURCE_DIR}/src/daemon/daemon_config.cpp
  ${PROJECT_SOURCE_DIR}/src/planner/planner_config.cpp ${PROJECT_SOURCE_DIR}/src/servo/servo_model.cpp
  ${PROJECT_SOURCE_DIR}/hal/canopen/canopen_config.cpp ${PROJECT_SOURCE_DIR}/hal/canopen/bus_load.cpp
  ${PROJECT_SOURCE_DIR}/hal/virtual/simulation_config.cpp)
file(GLOB fuzz_canopen_master_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/hal/canopen/*.cpp
  ${PROJECT_SOURCE_DIR}/hal/cia402/*.cpp ${PROJECT_SOURCE_DIR}/hal/virtual/*.cpp)
list(APPEND fuzz_canopen_master_sources ${PROJECT_SOURCE_DIR}/hal/actuator_hal.cpp
  ${PROJECT_SOURCE_DIR}/hal/can/virtual_bus.cpp ${PROJECT_SOURCE_DIR}/hal/can/fault_injector.cpp
  ${PROJECT_SOURCE_DIR}/hal/can/can_bus.cpp ${PROJECT_SOURCE_DIR}/hal/can/can_error.cpp
  ${PROJECT_SOURCE_DIR}/src/servo/servo_model.cpp ${PROJECT_SOURCE_DIR}/src/config/config_node.cpp)
set(fuzz_candump_log_sources ${PROJECT_SOURCE_DIR}/hal/can/candump_log.cpp)
# The UDP decoders: instrumented sources, plus the core library for the pose types they produce.
file(GLOB fuzz_udp_decoders_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/inputs/*.cpp)
list(APPEND fuzz_udp_decoders_sources ${PROJECT_SOURCE_DIR}/src/daemon/protocol.cpp)
set(fuzz_udp_decoders_libs stewart::protocol stewart::core)
# What the instrumented sources call beyond themselves comes from the project's libraries (built
# without coverage instrumentation; the linker takes only the objects still needed).
set(fuzz_request_parser_libs stewart::protocol stewart::core)
set(fuzz_config_loader_libs stewart::daemon)
set(fuzz_canopen_master_libs stewart::hal stewart::core)
set(fuzz_candump_log_libs stewart::hal)
set(fuzz_libs nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog Eigen3::Eigen yaml-cpp Threads::Threads)

foreach(name fuzz_request_parser fuzz_config_loader fuzz_udp_decoders fuzz_canopen_master fuzz_candump_log)
  add_executable(${name} ${name}.cpp ${${name}_sources})
  target_compile_options(${name} PRIVATE ${fuzz_flags})
  target_link_options(${name} PRIVATE ${fuzz_flags})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/include
    ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE ${fuzz_libs} ${${name}_libs})
  target_compile_definitions(${name} PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(name STREQUAL "fuzz_canopen_master")
    target_compile_options(${name} PRIVATE
      -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/fixture_coverage.ignorelist)
  endif()
  add_dependencies(fuzz_targets ${name})
  string(REPLACE "fuzz_" "" corpus ${name})
  # libFuzzer adds new inputs to the first directory: give it a scratch one, read the stored corpus second.
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/${corpus}-scratch)
  set(dict "")
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${corpus}.dict)
    set(dict "-dict='${CMAKE_CURRENT_SOURCE_DIR}/${corpus}.dict'")
  endif()
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
      sh -c "mkdir -p '${scratch}' && exec '$<TARGET_FILE:${name}>' -runs=${STEWART_FUZZ_RUNS} -max_len=8192 -timeout=10 ${dict} '${scratch}' '${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus}'")
  set_tests_properties(${name} PROPERTIES LABELS "fuzz" TIMEOUT 900)
endforeach()
