# stewart::core: geometry, kinematics, workspace, velocity regulation, path, bounds, scaling filter,
# planner, drive servo model and config loading. No I/O besides reading config/map files at set-up.
file(GLOB_RECURSE core_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/config/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/kinematics/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/workspace/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/planner/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/rig/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/servo/*.cpp)
add_library(stewart_core STATIC ${core_sources})
add_library(stewart::core ALIAS stewart_core)
target_include_directories(stewart_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(stewart_core PUBLIC Eigen3::Eigen yaml-cpp fmt::fmt PRIVATE $<BUILD_INTERFACE:stewart::warnings>)
# Installed as the CMake package `stewart` (cmake/StewartInstall.cmake): find_package(stewart) -> stewart::core.
set_target_properties(stewart_core PROPERTIES EXPORT_NAME core)
