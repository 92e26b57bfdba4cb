// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/latency_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::daemon {

std::size_t LatencyHistogram::bin_of(std::int64_t ns) noexcept {
  if (ns < 0) ns = 0;
  const std::int64_t us = ns / 1000;
  if (us < 200) return static_cast<std::size_t>(us);
  if (us < 2000) return 200 + static_cast<std::size_t>((us - 200) / 10);
  if (us < 20000) return 380 + static_cast<std::size_t>((us - 2000) / 100);
  return kBins - 1;
}

std::int64_t LatencyHistogram::upper_edge(std::size_t bin) noexcept {
  if (bin < 200) return static_cast<std::int64_t>(bin + 1) * 1000;
  if (bin < 380) return (200 + static_cast<std::int64_t>(bin - 200 + 1) * 10) * 1000;
  if (bin < 560) return (2000 + static_cast<std::int64_t>(bin - 380 + 1) * 100) * 1000;
  return 20'000'000;
}

void LatencyHistogram::record(std::int64_t ns) noexcept {
  if (ns < 0) ns = 0;
  ++bins_[bin_of(ns)];
  ++count_;
  max_ = std::max(max_, ns);
}

std::int64_t LatencyHistogram::quantile(double q) const noexcept {
  if (count_ == 0) return 0;
  q = std::clamp(q, 0.0, 1.0);
  // Rank of the sample that the quantile names (1-based), at least the first sample.
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBins; ++b) {
    seen += bins_[b];
    // The quantile cannot exceed the largest sample, so the bin edge is capped by max_.
    if (seen >= rank) return b == kBins - 1 ? max_ : std::min(upper_edge(b), max_);
  }
  return max_;
}

}  // namespace stewart::daemon
