# Daemon tests. Unit tests of the protocol and the lock-free hand-offs link stewart::daemon directly;
# the end-to-end tests start the real stewartd binary and talk to it only through its socket.
add_executable(test_protocol test_protocol.cpp)
target_link_libraries(test_protocol PRIVATE stewart::protocol stewart::test_support GTest::gtest stewart::warnings)
add_executable(test_lockfree test_lockfree.cpp)
target_link_libraries(test_lockfree PRIVATE stewart::daemon stewart::test_support GTest::gtest stewart::warnings)
stewart_add_property_test(test_protocol 20000)
stewart_add_property_test(test_lockfree 200)
