# stewart::inputs: decoders of the packets motion software sends (axis string, JSON datagram, DOF
# packet), the source allow-list and the `inputs.udp` config section. No sockets, no threads: the
# daemon's UDP receiver uses them, so do the tests, the fuzzer and stewart-udp-send.
add_library(stewart_inputs STATIC axis_format.cpp decode_error.cpp dof_packet.cpp ip_network.cpp json_datagram.cpp
  udp_input_config.cpp)
add_library(stewart::inputs ALIAS stewart_inputs)
target_include_directories(stewart_inputs PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(stewart_inputs PUBLIC stewart::core PRIVATE stewart::protocol fmt::fmt stewart::warnings)
