# libFuzzer targets for the request parser, the config loaders and the UDP input decoders. Built only with
# -DSTEWART_BUILD_FUZZERS=ON and clang (tools/run-tests.sh: CXX=clang++, target fuzz_targets); ctest
# label "fuzz" runs each for a bounded number of executions on a copy of the corpus in corpus/.
if(NOT STEWART_BUILD_FUZZERS)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STEWART_BUILD_FUZZERS needs clang (libFuzzer): configure with CXX=clang++")
endif()

set(STEWART_FUZZ_RUNS 20000 CACHE STRING "Executions per fuzz target in ctest")
set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
add_custom_target(fuzz_targets)

# The code under test is compiled into each fuzzer with coverage instrumentation (the libraries are
# built without it, so that the other targets of this build still link normally).
set(fuzz_request_parser_sources ${PROJECT_SOURCE_DIR}/src/daemon/protocol.cpp)
file(GLOB fuzz_config_loader_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/config/*.cpp)
list(APPEND fuzz_config_loader_sources ${PROJECT_SOURCE_DIR}/src/daemon/daemon_config.cpp
  ${PROJECT_SOURCE_DIR}/src/planner/planner_config.cpp)
set(fuzz_request_parser_libs stewart::protocol)
set(fuzz_config_loader_libs stewart::daemon)
file(GLOB fuzz_udp_decoders_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/inputs/*.cpp)
list(APPEND fuzz_udp_decoders_sources ${PROJECT_SOURCE_DIR}/src/daemon/protocol.cpp)
set(fuzz_udp_decoders_libs stewart::protocol stewart::core)

foreach(name fuzz_request_parser fuzz_config_loader fuzz_udp_decoders)
  add_executable(${name} ${name}.cpp ${${name}_sources})
  target_compile_options(${name} PRIVATE ${fuzz_flags})
  target_link_options(${name} PRIVATE ${fuzz_flags})
  target_link_libraries(${name} PRIVATE ${${name}_libs})
  target_compile_definitions(${name} PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(fuzz_targets ${name})
  string(REPLACE "fuzz_" "" corpus ${name})
  # libFuzzer adds new inputs to the first directory: give it a scratch one, read the stored corpus second.
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/${corpus}-scratch)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
      sh -c "mkdir -p '${scratch}' && exec '$<TARGET_FILE:${name}>' -runs=${STEWART_FUZZ_RUNS} -max_len=8192 -timeout=10 -dict='${CMAKE_CURRENT_SOURCE_DIR}/${corpus}.dict' '${scratch}' '${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus}'")
  set_tests_properties(${name} PROPERTIES LABELS "fuzz" TIMEOUT 900)
endforeach()
