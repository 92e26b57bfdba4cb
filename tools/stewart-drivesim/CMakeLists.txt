# stewart-drivesim: six simulated CiA 402 drives on a SocketCAN interface (vcan0), fault injection on stdin.
add_library(stewart_drivesim_commands STATIC drivesim_commands.cpp)
target_include_directories(stewart_drivesim_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stewart_drivesim_commands PUBLIC stewart::hal PRIVATE stewart::warnings)

add_executable(stewart-drivesim main.cpp)
target_link_libraries(stewart-drivesim PRIVATE stewart_drivesim_commands stewart::hal CLI11::CLI11 stewart::warnings)
# GCC 12 reports a false "potential null pointer dereference" inside CLI11's string splitting at -O2.
set_source_files_properties(main.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

if(STEWART_BUILD_TESTS)
  # Without kernel CAN (or without the interface) the tool must say so and exit 2.
  add_test(NAME stewart_drivesim_missing_interface COMMAND stewart-drivesim --interface stewart-no-such-can0 --quiet)
  set_tests_properties(stewart_drivesim_missing_interface PROPERTIES
    PASS_REGULAR_EXPRESSION "stewart-drivesim: cannot open CAN interface 'stewart-no-such-can0': ")
endif()
