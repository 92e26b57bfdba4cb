// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// error_of<E>(f): runs f and returns what() of the E it throws, or kNoError when it throws nothing.
// Tests compare whole messages, so a changed wording or a lost file:line:key shows up as a failure.

#include <exception>
#include <functional>
#include <string>

namespace stewart::test {

inline constexpr const char* kNoError = "(no error)";

template <class Error = std::exception>
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return kNoError;
}

}  // namespace stewart::test
