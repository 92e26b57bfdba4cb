# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Warning and sanitizer settings shared by every target through the interface target stewart::warnings.
add_library(stewart_warnings INTERFACE)
add_library(stewart::warnings ALIAS stewart_warnings)
target_compile_options(stewart_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(STEWART_WERROR)
  target_compile_options(stewart_warnings INTERFACE -Werror)
endif()

if(STEWART_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Adds every immediate subdirectory of the current source dir that has a CMakeLists.txt, except those
# named in the arguments (already added explicitly).
function(stewart_add_subdirectories)
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT children)
  foreach(child IN LISTS children)
    if(child IN_LIST ARGN)
      continue()
    endif()
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()
