# Supervision of the CANopen master and the HAL's last line (manual clock, in-process bus), and the
# daemon's fault classes (controller + virtual backend).
add_executable(test_master_supervision test_master_supervision.cpp test_command_guard.cpp)
target_link_libraries(test_master_supervision PRIVATE stewart::hal GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_master_supervision)
