# Supervision of the CANopen master and the HAL's last line (manual clock, in-process bus), and the
# daemon's fault classes (controller + virtual backend).
add_executable(test_master_supervision test_master_supervision.cpp test_command_guard.cpp)
target_link_libraries(test_master_supervision PRIVATE stewart::hal stewart::test_support GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_master_supervision)

# Random fault injections during random moves: each fault class ends as specified (--count/--seed).
add_executable(test_fault_stops test_fault_stops.cpp)
target_link_libraries(test_fault_stops PRIVATE stewart::daemon stewart::test_support GTest::gtest stewart::warnings)
target_compile_definitions(test_fault_stops PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stewart_add_property_test(test_fault_stops 16)
