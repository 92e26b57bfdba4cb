# The paper's experiments (single-axis filter test, platform test with the servo model); plots and the
# Markdown tables come from plot_experiments.py, run_experiments.sh runs everything.
add_executable(stewart-experiments experiments.cpp)
target_link_libraries(stewart-experiments PRIVATE stewart_plan_support stewart::warnings)
