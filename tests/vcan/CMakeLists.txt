# Issue 6: the daemon against simulated drives on a real kernel CAN bus, candump capture and replay,
# and the golden CANopen log.

# Golden replay (in-process bus, runs everywhere): the master must reproduce tests/data/golden-boot-move.log.
add_executable(test_golden_replay test_golden_replay.cpp golden_session.cpp)
target_link_libraries(test_golden_replay PRIVATE stewart::hal GTest::gtest fmt::fmt stewart::warnings)
target_compile_definitions(test_golden_replay PRIVATE
  STEWART_GOLDEN_LOG="${PROJECT_SOURCE_DIR}/tests/data/golden-boot-move.log")
add_test(NAME test_golden_replay COMMAND test_golden_replay)
set_tests_properties(test_golden_replay PROPERTIES LABELS "canopen;golden")

# The daemon (canopen backend) and stewart-drivesim as separate processes on vcan0, candump capture and
# canplayer replay. Label "vcan": tools/vcan-vm/run-vcan-tests.sh runs it on a kernel CAN stack and copies
# the REQUIRED_FILES (programs and configs) into the VM.
add_executable(test_daemon_vcan test_daemon_vcan.cpp ${PROJECT_SOURCE_DIR}/tests/daemon/daemon_process.cpp)
target_include_directories(test_daemon_vcan PRIVATE ${PROJECT_SOURCE_DIR}/tests/daemon)
target_link_libraries(test_daemon_vcan PRIVATE stewart::protocol stewart::hal GTest::gtest stewart::warnings)
set(stewart_vcan_config ${CMAKE_CURRENT_SOURCE_DIR}/stewartd-vcan.yaml)
target_compile_definitions(test_daemon_vcan PRIVATE
  STEWARTD_BINARY="$<TARGET_FILE:stewartd>" STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STEWART_DRIVESIM_BINARY="$<TARGET_FILE:stewart-drivesim>" STEWARTCTL_BINARY="$<TARGET_FILE:stewartctl>"
  STEWART_VCAN_CONFIG="${stewart_vcan_config}")
add_dependencies(test_daemon_vcan stewartd stewart-drivesim stewartctl)
add_test(NAME test_daemon_vcan COMMAND test_daemon_vcan)
set_tests_properties(test_daemon_vcan PROPERTIES LABELS "vcan" TIMEOUT 150 RUN_SERIAL TRUE
  REQUIRED_FILES "$<TARGET_FILE:stewartd>;$<TARGET_FILE:stewart-drivesim>;$<TARGET_FILE:stewartctl>;${stewart_vcan_config};${PROJECT_SOURCE_DIR}/config/rigs/paper-rig.yaml")
