# Decoders of the UDP input formats against hand-written bytes, encode/decode round trips and hostile
# bytes (property test: --count/--seed), the allow-list and the inputs.udp config section.
add_executable(test_inputs test_axis_format.cpp test_dof_and_json.cpp test_ip_network.cpp test_udp_input_config.cpp)
target_link_libraries(test_inputs PRIVATE stewart::inputs stewart::test_support GTest::gtest stewart::warnings)
stewart_add_property_test(test_inputs 20000)
