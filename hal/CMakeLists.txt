# stewart::hal: the actuator HAL interface and its backends. Sources sit in one folder per layer:
# can/ (bus interface, SocketCAN, in-process virtual bus, candump logs), canopen/ (CiA 301/402 master),
# virtual/ (simulated CiA 402 drives), backends/ (ActuatorHal implementations).
file(GLOB_RECURSE hal_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(stewart_hal STATIC ${hal_sources})
add_library(stewart::hal ALIAS stewart_hal)
target_include_directories(stewart_hal PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_hal PUBLIC stewart::core fmt::fmt Threads::Threads PRIVATE spdlog::spdlog stewart::warnings)
