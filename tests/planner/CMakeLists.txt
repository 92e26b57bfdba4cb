# Planner tests: bounds generator, scaling filter, paths, the planner (deterministic, property,
# no-allocation) and the step benchmark.
add_executable(test_planner_units test_bounds.cpp test_scaling_filter.cpp test_path.cpp)
target_link_libraries(test_planner_units PRIVATE stewart::core stewart::test_support GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_planner_units)
