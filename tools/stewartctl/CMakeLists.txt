# stewartctl: the command-line client of stewartd (every protocol command, streams, status --watch).
add_executable(stewartctl stewartctl.cpp monitor.cpp)
target_link_libraries(stewartctl PRIVATE stewart::protocol CLI11::CLI11 fmt::fmt stewart::warnings)
install(TARGETS stewartctl RUNTIME DESTINATION bin)
