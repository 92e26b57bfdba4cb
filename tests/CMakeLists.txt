find_package(GTest REQUIRED)
include(GoogleTest)
if(STEWART_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# One folder per layer or scenario family; each adds its own test executables.
add_subdirectory(support)
stewart_add_subdirectories(support)
