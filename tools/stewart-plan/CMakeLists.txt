# stewart-plan: the planner offline (rig + target file -> per-cycle CSV + summary). plan_support is shared
# with the paper experiments in tools/experiments.
add_library(stewart_plan_support STATIC plan_support.cpp)
target_include_directories(stewart_plan_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stewart_plan_support PUBLIC stewart::core PRIVATE stewart::warnings)

add_executable(stewart-plan main.cpp)
target_link_libraries(stewart-plan PRIVATE stewart_plan_support CLI11::CLI11 stewart::warnings)
# CLI11 2.1 (Debian 12) trips GCC 12's -Wnull-dereference inside its own string splitting.
set_source_files_properties(main.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
