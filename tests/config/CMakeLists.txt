add_executable(test_config_node test_config_node.cpp)
target_link_libraries(test_config_node PRIVATE stewart::core stewart::test_support GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_config_node)
