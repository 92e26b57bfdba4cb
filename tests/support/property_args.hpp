// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Property tests take the number of random cases and the seed from the command line:
//   test_binary --count=100000 --seed=42 [gtest flags]
// Use STEWART_PROPERTY_MAIN() instead of gtest_main; failures print the seed and the case index so a
// failing case can be replayed.

#include <cstdint>

namespace stewart::test {

struct PropertyArgs {
  std::uint64_t count = 1000;
  std::uint64_t seed = 1;
};

/// Parsed from argv by property_main(); defaults when not given.
const PropertyArgs& property_args();

/// Removes --count= and --seed= from argv, runs gtest. Returns the process exit code.
int property_main(int argc, char** argv);

}  // namespace stewart::test

#define STEWART_PROPERTY_MAIN() \
  int main(int argc, char** argv) { return ::stewart::test::property_main(argc, argv); }
