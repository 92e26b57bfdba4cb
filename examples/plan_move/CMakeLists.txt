add_executable(plan_move plan_move.cpp)
target_compile_features(plan_move PRIVATE cxx_std_20)
target_link_libraries(plan_move PRIVATE stewart::core)
