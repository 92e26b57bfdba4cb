// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The lock-free hand-offs between the loop thread and the others: the SPSC queue delivers every element
// once and in order across threads; the seqlock never returns a torn snapshot; the latency histogram's
// quantiles match a sorted reference to within one bin.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <thread>
#include <vector>

#include "daemon/latency_histogram.hpp"
#include "daemon/seqlock.hpp"
#include "daemon/spsc_queue.hpp"
#include "support/property_args.hpp"

namespace stewart::daemon {
namespace {

TEST(SpscQueue, FullAndEmpty) {
  SpscQueue<int, 4> q;
  int out = 0;
  EXPECT_FALSE(q.try_pop(out));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.try_push(i));
  EXPECT_FALSE(q.try_push(99));
  EXPECT_EQ(q.size_approx(), 4u);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(q.try_pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(q.try_pop(out));
}

TEST(SpscQueue, TwoThreadsDeliverEverythingInOrder) {
  const std::uint64_t n = std::max<std::uint64_t>(test::property_args().count * 100, 10000);
  auto q = std::make_unique<SpscQueue<std::uint64_t, 64>>();
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < n;) {
      if (q->try_push(i)) ++i;
      else std::this_thread::yield();
    }
  });
  std::uint64_t expected = 0;
  while (expected < n) {
    std::uint64_t v = 0;
    if (q->try_pop(v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
}

struct Snapshot {
  std::uint64_t a = 0;
  double values[32] = {};
  std::uint64_t b = 0;
};

TEST(Seqlock, ReadersNeverSeeATornSnapshot) {
  Seqlock<Snapshot> lock;
  std::atomic<bool> done{false};
  const std::uint64_t writes = std::max<std::uint64_t>(test::property_args().count * 50, 20000);
  std::thread writer([&] {
    Snapshot s;
    for (std::uint64_t i = 1; i <= writes; ++i) {
      s.a = i;
      for (double& v : s.values) v = static_cast<double>(i);
      s.b = i;
      lock.store(s);
    }
    done = true;
  });
  std::uint64_t reads = 0, last = 0;
  while (!done || reads < 10) {
    const Snapshot s = lock.load();
    ASSERT_EQ(s.a, s.b);
    for (double v : s.values) ASSERT_EQ(v, static_cast<double>(s.a));
    ASSERT_GE(s.a, last);  // versions never go backwards
    last = s.a;
    ++reads;
  }
  writer.join();
  EXPECT_EQ(lock.version(), writes);
  EXPECT_EQ(lock.load().a, writes);
}

TEST(LatencyHistogram, BinsAreContiguous) {
  for (std::size_t b = 0; b + 1 < LatencyHistogram::kBins; ++b) {
    const std::int64_t edge = LatencyHistogram::upper_edge(b);
    EXPECT_EQ(LatencyHistogram::bin_of(edge - 1), b) << b;
    EXPECT_EQ(LatencyHistogram::bin_of(edge), b + 1) << b;
  }
  EXPECT_EQ(LatencyHistogram::bin_of(-5), 0u);
  EXPECT_EQ(LatencyHistogram::bin_of(1'000'000'000), LatencyHistogram::kBins - 1);
}

TEST(LatencyHistogram, QuantilesMatchSortedSamples) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed);
  std::lognormal_distribution<double> dist(std::log(20'000.0), 1.2);  // ~20 us median, long tail
  for (int round = 0; round < 20; ++round) {
    LatencyHistogram h;
    std::vector<std::int64_t> samples(static_cast<std::size_t>(std::max<std::uint64_t>(args.count, 100)));
    for (auto& s : samples) {
      s = static_cast<std::int64_t>(dist(rng));
      h.record(s);
    }
    std::sort(samples.begin(), samples.end());
    EXPECT_EQ(h.max(), samples.back());
    EXPECT_EQ(h.count(), samples.size());
    for (double q : {0.0, 0.5, 0.9, 0.99, 1.0}) {
      const auto rank = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples.size()))));
      const std::int64_t exact = samples[rank - 1];
      const std::int64_t got = h.quantile(q);
      // The reported value is the upper edge of the exact sample's bin, capped at the maximum.
      const std::size_t bin = LatencyHistogram::bin_of(exact);
      const std::int64_t expected =
          bin == LatencyHistogram::kBins - 1 ? samples.back() : std::min(LatencyHistogram::upper_edge(bin), samples.back());
      EXPECT_EQ(got, expected) << "q=" << q << " exact=" << exact;
      EXPECT_GE(got, exact);
    }
  }
  LatencyHistogram empty;
  EXPECT_EQ(empty.quantile(0.5), 0);
}

}  // namespace
}  // namespace stewart::daemon

STEWART_PROPERTY_MAIN()
