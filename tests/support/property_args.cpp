// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "support/property_args.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace stewart::test {

namespace {
PropertyArgs g_args;

bool parse_u64(const char* text, std::uint64_t& out) {
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (end == text || *end != '\0') return false;
  out = v;
  return true;
}
}  // namespace

const PropertyArgs& property_args() { return g_args; }

int property_main(int argc, char** argv) {
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (std::strncmp(a, "--count=", 8) == 0) {
      if (!parse_u64(a + 8, g_args.count)) {
        std::fprintf(stderr, "bad --count value '%s'\n", a + 8);
        return 2;
      }
    } else if (std::strncmp(a, "--seed=", 7) == 0) {
      if (!parse_u64(a + 7, g_args.seed)) {
        std::fprintf(stderr, "bad --seed value '%s'\n", a + 7);
        return 2;
      }
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  std::printf("property test: --count=%llu --seed=%llu\n", static_cast<unsigned long long>(g_args.count),
              static_cast<unsigned long long>(g_args.seed));
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

}  // namespace stewart::test
