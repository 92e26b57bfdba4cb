# Workspace map (levels, nesting, rated-region check, save/load, statistics) and lambda_v.
add_executable(test_workspace test_workspace_map.cpp test_velocity_regulation.cpp)
target_link_libraries(test_workspace PRIVATE stewart::core stewart::test_support GTest::gtest_main stewart::warnings)
target_compile_definitions(test_workspace PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# One ctest for the whole binary: the paper rig's map is built once per process (0.5 s in release, much
# longer under ASan at -O0), and every map test shares it.
add_test(NAME test_workspace COMMAND test_workspace)
set_tests_properties(test_workspace PROPERTIES TIMEOUT 600)
