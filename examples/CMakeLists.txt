# Programs built against the installed CMake package `stewart` (not part of the main build):
#   cmake --install <build> --component dev --prefix <prefix>
#   cmake -S examples -B <dir> -DCMAKE_PREFIX_PATH=<prefix> && cmake --build <dir>
# tools/check-cmake-package.sh does this and runs them.
cmake_minimum_required(VERSION 3.25)
project(stewart_examples LANGUAGES CXX)

find_package(stewart 0.1 REQUIRED)

add_subdirectory(plan_move)
