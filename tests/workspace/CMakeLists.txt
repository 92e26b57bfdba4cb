# Workspace map (levels, nesting, rated-region check, save/load, statistics) and lambda_v.
add_executable(test_workspace test_workspace_map.cpp test_velocity_regulation.cpp)
target_link_libraries(test_workspace PRIVATE stewart::core stewart::test_support GTest::gtest_main stewart::warnings)
target_compile_definitions(test_workspace PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_workspace PROPERTIES TIMEOUT 300)
