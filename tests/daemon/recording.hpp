// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The recorder's CSV as the end-to-end daemon tests read it, and the limit check on the commanded leg
// lengths by finite differences.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "stewart/types.hpp"

namespace stewart::test {

/// A recorder CSV: the header's column names and the rows as numbers.
struct Recording {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;

  /// The index of column `name`; a missing column is a test failure (and the index is past the end).
  std::size_t col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << "no column " << name;
    return static_cast<std::size_t>(it - header.begin());
  }

  /// Column `name` of every row.
  std::vector<double> column(const std::string& name) const {
    const std::size_t c = col(name);
    std::vector<double> values;
    if (c == header.size()) return values;
    values.reserve(rows.size());
    for (const auto& row : rows) values.push_back(row[c]);
    return values;
  }

  /// The six columns `<prefix>0` .. `<prefix>5` of every row (prefix "l": the commanded leg lengths [m],
  /// "ldot" [m/s], "lddot" [m/s^2]).
  std::vector<std::array<double, kLegs>> legs(const std::string& prefix = "l") const {
    std::array<std::size_t, kLegs> c{};
    for (std::size_t i = 0; i < kLegs; ++i) {
      c[i] = col(prefix + std::to_string(i));
      if (c[i] == header.size()) return {};
    }
    std::vector<std::array<double, kLegs>> values;
    values.reserve(rows.size());
    for (const auto& row : rows) {
      std::array<double, kLegs> v{};
      for (std::size_t i = 0; i < kLegs; ++i) v[i] = row[c[i]];
      values.push_back(v);
    }
    return values;
  }
};

/// Reads a recording; a row whose field count differs from the header's is a test failure and is left
/// out (so every kept row can be indexed by col()).
inline Recording read_recording(const std::string& path) {
  Recording r;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open the recording " << path;
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string f; std::getline(hs, f, ',');) r.header.push_back(f);
  for (std::size_t line_number = 2; std::getline(in, line); ++line_number) {
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) row.push_back(std::stod(f));
    EXPECT_EQ(row.size(), r.header.size()) << path << ":" << line_number;
    if (row.size() == r.header.size()) r.rows.push_back(std::move(row));
  }
  return r;
}

/// Largest |velocity|, |acceleration| and |jerk| of the commanded leg lengths l0..l5 by finite
/// differences over consecutive rows (one row per loop period `ts`; the recording must have dropped
/// none), with the row where each is largest.
struct LegUse {
  double velocity = 0, acceleration = 0, jerk = 0;
  std::size_t velocity_row = 0, acceleration_row = 0, jerk_row = 0;
};
inline LegUse leg_use_by_finite_differences(const Recording& r, double ts) {
  LegUse use;
  const auto legs = r.legs("l");
  const auto keep = [](double value, double& worst, std::size_t& worst_row, std::size_t row) {
    if (std::abs(value) > worst) worst = std::abs(value), worst_row = row;
  };
  for (std::size_t i = 0; i < kLegs; ++i) {
    for (std::size_t k = 2; k < legs.size(); ++k) {
      const double v = (legs[k][i] - legs[k - 1][i]) / ts;
      const double a = (legs[k][i] - 2 * legs[k - 1][i] + legs[k - 2][i]) / (ts * ts);
      keep(v, use.velocity, use.velocity_row, k);
      keep(a, use.acceleration, use.acceleration_row, k);
      if (k < 3) continue;
      const double j = (legs[k][i] - 3 * (legs[k - 1][i] - legs[k - 2][i]) - legs[k - 3][i]) / (ts * ts * ts);
      keep(j, use.jerk, use.jerk_row, k);
    }
  }
  return use;
}

}  // namespace stewart::test
