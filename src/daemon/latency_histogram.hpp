// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Fixed-size histogram of durations (loop lateness, per-step compute time). Bins are 1 us wide up to
// 200 us, 10 us up to 2 ms and 100 us up to 20 ms, with one overflow bin, so quantiles are exact to the
// bin width over the range a 2 ms loop cares about. record() is RT-safe (no allocation, O(1)).

#include <array>
#include <cstdint>

namespace stewart::daemon {

class LatencyHistogram {
 public:
  static constexpr std::size_t kBins = 200 + 180 + 180 + 1;

  /// Adds one sample [ns]; negative values count as 0. RT thread, no allocation.
  void record(std::int64_t ns) noexcept;

  /// Smallest bin upper edge [ns] at or below which a fraction q in [0, 1] of the samples lie; 0 when
  /// empty. The overflow bin reports the maximum seen. RT-safe (O(kBins)).
  std::int64_t quantile(double q) const noexcept;

  std::int64_t max() const noexcept { return max_; }  ///< largest sample [ns]
  std::uint64_t count() const noexcept { return count_; }
  void reset() noexcept { *this = LatencyHistogram{}; }

  /// Bin index and edges, exposed for tests.
  static std::size_t bin_of(std::int64_t ns) noexcept;
  static std::int64_t upper_edge(std::size_t bin) noexcept;  ///< [ns]

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ = 0;
};

}  // namespace stewart::daemon
