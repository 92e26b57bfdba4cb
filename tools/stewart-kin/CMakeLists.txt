# stewart-kin: leg lengths, stroke, kappa, workspace level, lambda_v and FK per pose; workspace map stats,
# map file and slice pictures.
add_executable(stewart-kin main.cpp)
target_link_libraries(stewart-kin PRIVATE stewart::core CLI11::CLI11 nlohmann_json::nlohmann_json stewart::warnings)
# CLI11 2.1 (Debian 12) trips GCC 12's -Wnull-dereference inside its own string splitting (inlined here);
# source-file options come after the target's warning flags, so this one wins.
set_source_files_properties(main.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
target_compile_definitions(stewart-kin PRIVATE
  STEWART_PLOT_SCRIPT="${STEWART_PLOT_SCRIPT_FILE}"
  STEWART_DEFAULT_RIG="${STEWART_DEFAULT_RIG_FILE}")   # cmake/StewartInstallDirs.cmake

# Its ctest (stewart_kin_paper_rig, check_stewart_kin.sh) is registered in tests/kinematics/, after enable_testing().
