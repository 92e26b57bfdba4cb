# stewart-udp-send: replays a CSV of poses or axis values over UDP in the format of a deployment
# config's inputs.udp section, at a given rate, with optional jitter, loss and reordering.
add_executable(stewart-udp-send main.cpp)
target_link_libraries(stewart-udp-send PRIVATE stewart::daemon stewart::inputs CLI11::CLI11 stewart::warnings)
# CLI11 2.1 (Debian 12) trips GCC 12's -Wnull-dereference inside its own string splitting (inlined here).
set_source_files_properties(main.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
install(TARGETS stewart-udp-send RUNTIME DESTINATION bin)
