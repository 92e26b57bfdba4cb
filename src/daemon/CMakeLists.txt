# stewartd: the daemon (loop thread, command server, telemetry, systemd glue, main).
# stewart::protocol is the request/response definition and the socket client shared with stewartctl
# (no HAL code, no planner);
# stewart_daemon holds everything else but main() so that the tests link the same code.
add_library(stewart_protocol STATIC protocol.cpp client.cpp)
add_library(stewart::protocol ALIAS stewart_protocol)
# (hal/simulated_fault.hpp, header-only, is the one definition of the inject_fault kinds)
target_include_directories(stewart_protocol PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_protocol PUBLIC nlohmann_json::nlohmann_json fmt::fmt Eigen3::Eigen
  PRIVATE stewart::warnings)

file(GLOB daemon_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM daemon_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/protocol.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/client.cpp)
add_library(stewart_daemon STATIC ${daemon_sources})
add_library(stewart::daemon ALIAS stewart_daemon)
target_include_directories(stewart_daemon PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(stewart_daemon
  PUBLIC stewart::protocol stewart::inputs stewart::hal stewart::core nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt Threads::Threads
  PRIVATE stewart::warnings)
target_compile_definitions(stewart_daemon PUBLIC STEWARTD_VERSION="${PROJECT_VERSION}")
if(SYSTEMD_FOUND)
  target_link_libraries(stewart_daemon PUBLIC PkgConfig::SYSTEMD)
  target_compile_definitions(stewart_daemon PUBLIC STEWART_HAVE_SYSTEMD=1)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(stewartd main.cpp)
  target_link_libraries(stewartd PRIVATE stewart::daemon CLI11::CLI11 stewart::warnings)
  install(TARGETS stewartd RUNTIME DESTINATION sbin)
endif()
