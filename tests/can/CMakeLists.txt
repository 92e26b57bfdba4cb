# CAN bus layer tests: the in-process virtual bus, candump logs, and SocketCAN (label "vcan": they run
# where vcan0 exists, e.g. inside the tools/vcan-vm harness, and skip with the reason elsewhere).
add_executable(test_virtual_bus test_virtual_bus.cpp)
target_link_libraries(test_virtual_bus PRIVATE stewart::hal stewart::test_support GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_virtual_bus)
