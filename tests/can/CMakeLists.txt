# CAN bus layer tests: the in-process virtual bus, candump logs, and SocketCAN (label "vcan": they run
# where vcan0 exists, e.g. inside the tools/vcan-vm harness, and skip with the reason elsewhere).
add_executable(test_virtual_bus test_virtual_bus.cpp)
target_link_libraries(test_virtual_bus PRIVATE stewart::hal stewart::test_support GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_virtual_bus)

add_executable(test_candump_log test_candump_log.cpp)
target_link_libraries(test_candump_log PRIVATE stewart::hal stewart::test_support GTest::gtest stewart::warnings)
stewart_add_property_test(test_candump_log 2000)
# can-utils' own parser checks the format where it is installed (tests skip without it).
find_program(STEWART_CANPLAYER canplayer)
find_program(STEWART_LOG2ASC log2asc)
target_compile_definitions(test_candump_log PRIVATE
  STEWART_CANPLAYER="${STEWART_CANPLAYER}" STEWART_LOG2ASC="${STEWART_LOG2ASC}")
# The can-utils parser check needs AF_CAN (canplayer opens a socket even for stdout=): run it with vcan.
add_test(NAME test_candump_log_canutils COMMAND test_candump_log --gtest_filter=CandumpLog.CanUtils*)
set_tests_properties(test_candump_log_canutils PROPERTIES LABELS "vcan")

add_executable(test_socketcan_setup test_socketcan_setup.cpp)
target_link_libraries(test_socketcan_setup PRIVATE stewart::hal GTest::gmock GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_socketcan_setup)

# Needs vcan0: one ctest entry for the whole binary, labelled "vcan" (run by tools/vcan-vm).
add_executable(test_socketcan_vcan test_socketcan_vcan.cpp)
target_link_libraries(test_socketcan_vcan PRIVATE stewart::hal stewart::test_support GTest::gmock GTest::gtest_main
                      stewart::warnings)
add_test(NAME test_socketcan_vcan COMMAND test_socketcan_vcan)
set_tests_properties(test_socketcan_vcan PROPERTIES LABELS "vcan")
# The same set-up checks on a kernel with CAN (missing / non-CAN interface messages).
add_test(NAME test_socketcan_setup_vcan COMMAND test_socketcan_setup)
set_tests_properties(test_socketcan_setup_vcan PROPERTIES LABELS "vcan")

if(STEWART_BUILD_BENCHMARKS)
  add_executable(bench_can_bus bench_can_bus.cpp)
  target_link_libraries(bench_can_bus PRIVATE stewart::hal benchmark::benchmark stewart::warnings)
endif()

add_executable(test_virtual_bus_property test_virtual_bus_property.cpp)
target_link_libraries(test_virtual_bus_property PRIVATE stewart::hal stewart::test_support GTest::gtest stewart::warnings)
stewart_add_property_test(test_virtual_bus_property 2000)
