# Daemon tests. Unit tests of the protocol and the lock-free hand-offs link stewart::daemon directly;
# the end-to-end tests start the real stewartd binary and talk to it only through its socket.
add_executable(test_protocol test_protocol.cpp)
target_link_libraries(test_protocol PRIVATE stewart::protocol stewart::test_support GTest::gtest stewart::warnings)
add_executable(test_lockfree test_lockfree.cpp)
target_link_libraries(test_lockfree PRIVATE stewart::daemon stewart::test_support GTest::gtest stewart::warnings)
stewart_add_property_test(test_protocol 20000)
stewart_add_property_test(test_lockfree 200)

# An end-to-end test <name>.cpp that starts the real stewartd (label daemon, run alone: each case runs a
# daemon with a 500 Hz loop, and the shared cores must not be oversubscribed) with the time-out [s].
function(stewart_add_daemon_test name timeout)
  add_executable(${name} ${name}.cpp daemon_process.cpp)
  target_link_libraries(${name} PRIVATE stewart::protocol GTest::gtest_main stewart::warnings)
  target_compile_definitions(${name} PRIVATE STEWARTD_BINARY="$<TARGET_FILE:stewartd>"
    STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} stewartd)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "daemon" TIMEOUT ${timeout} RUN_SERIAL TRUE)
endfunction()

# End-to-end: the real stewartd on the virtual backend, through its socket only.
stewart_add_daemon_test(test_daemon 600)

# End-to-end position reference: home_drives with incremental encoders, absolute plausibility at start.
stewart_add_daemon_test(test_home_drives 300)

# End-to-end UDP input: the real stewartd fed by the real stewart-udp-send and by hand-made datagrams.
add_executable(test_udp_input test_udp_input.cpp daemon_process.cpp)
target_link_libraries(test_udp_input PRIVATE stewart::protocol stewart::inputs fmt::fmt GTest::gtest_main
  stewart::warnings)
target_compile_definitions(test_udp_input PRIVATE STEWARTD_BINARY="$<TARGET_FILE:stewartd>"
  STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}" STEWART_UDP_SEND="$<TARGET_FILE:stewart-udp-send>")
add_dependencies(test_udp_input stewartd stewart-udp-send)
add_test(NAME test_udp_input COMMAND test_udp_input)
set_tests_properties(test_udp_input PROPERTIES LABELS "daemon;no_sanitizer" TIMEOUT 600 RUN_SERIAL TRUE)

# The loop body is allocation-free (counting operator new on the loop's thread).
add_executable(test_loop_alloc test_loop_alloc.cpp)
target_link_libraries(test_loop_alloc PRIVATE stewart::daemon stewart::test_support GTest::gtest stewart::warnings)
target_compile_definitions(test_loop_alloc PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stewart_add_property_test(test_loop_alloc 300)
set_tests_properties(test_loop_alloc PROPERTIES RUN_SERIAL TRUE)

# Engage / park with a lost input in the middle and a neutral-frame stream, on the real stewartd.
add_executable(test_engage_park test_engage_park.cpp daemon_process.cpp)
target_link_libraries(test_engage_park PRIVATE stewart::protocol stewart::core GTest::gtest_main stewart::warnings)
target_compile_definitions(test_engage_park PRIVATE STEWARTD_BINARY="$<TARGET_FILE:stewartd>"
  STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_engage_park stewartd)
add_test(NAME test_engage_park COMMAND test_engage_park)
set_tests_properties(test_engage_park PROPERTIES LABELS "daemon;no_sanitizer" TIMEOUT 600 RUN_SERIAL TRUE)

# stewartctl monitor under tmux against the virtual rig: the fields on the captured pane, q and SIGINT.
add_test(NAME test_monitor COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_monitor.sh $<TARGET_FILE:stewartd>
                                   $<TARGET_FILE:stewartctl> ${PROJECT_SOURCE_DIR})
# stewartctl stream: a refusal that ends the stream (not_enabled before engage) stops the sending.
add_test(NAME test_stewartctl_stream COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_stewartctl_stream.sh
                                            $<TARGET_FILE:stewartd> $<TARGET_FILE:stewartctl> ${PROJECT_SOURCE_DIR})
set_tests_properties(test_stewartctl_stream PROPERTIES LABELS "daemon" TIMEOUT 300 RUN_SERIAL TRUE)
# test_udp_input, test_engage_park and test_monitor stream in follow mode for seconds: a Debug ASan stewartd
# cannot hold the 500 Hz loop through that on a 2-core machine (250 overruns in a row latch the overrun
# fault), so the sanitizer stage leaves them out (label no_sanitizer); the release stage runs them.
set_tests_properties(test_monitor PROPERTIES LABELS "daemon;no_sanitizer" TIMEOUT 300 RUN_SERIAL TRUE)

# The recorder's derivative columns against the finite differences of its recorded lengths, on the real
# stewartd.
stewart_add_daemon_test(test_recorder 300)

# The real stewartd with a jerk limit (config/rigs/paper-rig-jerk.yaml): moves, a retarget, a stop and a
# jerk-limited follow stream judged on the recording.
stewart_add_daemon_test(test_daemon_jerk 300)
