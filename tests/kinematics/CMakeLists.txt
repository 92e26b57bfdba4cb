# Kinematic core: geometry, IK, Jacobians, T/T'/T'', FK, kappa, rig config; property test and benchmark.
add_executable(test_kinematics test_kinematics.cpp test_rig_config.cpp)
target_link_libraries(test_kinematics PRIVATE stewart::core stewart::test_support GTest::gtest_main stewart::warnings)
target_compile_definitions(test_kinematics PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_kinematics)

# IK -> FK round trip and T'/T'' against finite differences on random poses and paths.
add_executable(test_kinematics_property test_kinematics_property.cpp)
target_link_libraries(test_kinematics_property PRIVATE stewart::core stewart::test_support stewart::warnings)
target_compile_definitions(test_kinematics_property PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stewart_add_property_test(test_kinematics_property 100000)

# The stewart-kin tool on the paper's rig, run as a user would, its output checked against known values.
add_test(NAME stewart_kin_paper_rig
         COMMAND ${PROJECT_SOURCE_DIR}/tools/stewart-kin/check_stewart_kin.sh $<TARGET_FILE:stewart-kin>
                 ${PROJECT_SOURCE_DIR}/config/rigs/paper-rig.yaml)
set_tests_properties(stewart_kin_paper_rig PROPERTIES TIMEOUT 300)

if(STEWART_BUILD_BENCHMARKS)
  add_executable(bench_kinematics bench_kinematics.cpp)
  target_link_libraries(bench_kinematics PRIVATE stewart::core benchmark::benchmark stewart::warnings)
  target_compile_definitions(bench_kinematics PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Neutral-relative frames about a pivot: round trips, against the kinematics, closed-form roll, limits.
add_executable(test_pivot_frame test_pivot_frame.cpp)
target_link_libraries(test_pivot_frame PRIVATE stewart::core stewart::test_support stewart::warnings)
target_compile_definitions(test_pivot_frame PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stewart_add_property_test(test_pivot_frame 20000)
