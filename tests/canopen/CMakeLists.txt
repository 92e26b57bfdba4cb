# CANopen master and simulated CiA 402 drives, on the in-process virtual bus (runs everywhere).
add_executable(test_canopen_codecs test_codecs.cpp)
target_link_libraries(test_canopen_codecs PRIVATE stewart::hal GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_canopen_codecs)

add_executable(test_canopen_config test_config_and_load.cpp)
target_link_libraries(test_canopen_config PRIVATE stewart::hal stewart::test_support GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_canopen_config)

add_executable(test_canopen_master test_master.cpp test_sdo.cpp test_drive_objects.cpp test_simulated_drive.cpp
  test_homing.cpp test_position_plausibility.cpp test_setpoint_extrapolation.cpp)
target_link_libraries(test_canopen_master PRIVATE stewart::hal stewart::test_support GTest::gtest_main stewart::warnings)
target_compile_definitions(test_canopen_master PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_canopen_master)

add_executable(test_drivesim_commands test_drivesim_commands.cpp)
target_link_libraries(test_drivesim_commands PRIVATE stewart_drivesim_commands stewart::hal GTest::gtest_main stewart::warnings)
gtest_discover_tests(test_drivesim_commands)

if(STEWART_BUILD_BENCHMARKS)
  add_executable(bench_canopen_cycle bench_canopen_cycle.cpp)
  target_link_libraries(bench_canopen_cycle PRIVATE stewart::hal benchmark::benchmark stewart::warnings)
endif()

# Over a real kernel CAN stack (vcan0): run by tools/vcan-vm, skipped with the reason elsewhere.
add_executable(test_canopen_vcan test_canopen_vcan.cpp)
target_link_libraries(test_canopen_vcan PRIVATE stewart::hal GTest::gtest_main stewart::warnings)
add_test(NAME test_canopen_vcan COMMAND test_canopen_vcan)
set_tests_properties(test_canopen_vcan PROPERTIES LABELS "vcan" TIMEOUT 120)

add_executable(test_canopen_master_property test_master_property.cpp)
target_link_libraries(test_canopen_master_property PRIVATE stewart::hal stewart::test_support stewart::warnings)
stewart_add_property_test(test_canopen_master_property 100)

# stewartd --check-config --probe-bus on the virtual rig: the simulated drives answer and match.
add_test(NAME stewartd_probe_bus_virtual
         COMMAND stewartd --config ${PROJECT_SOURCE_DIR}/config/stewartd-virtual.yaml --check-config --probe-bus)
set_tests_properties(stewartd_probe_bus_virtual PROPERTIES PASS_REGULAR_EXPRESSION "bus probe OK: every configured drive answered")
