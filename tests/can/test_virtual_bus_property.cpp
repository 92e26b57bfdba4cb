// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Random schedules on the virtual bus against a reference model: random endpoints and ring sizes,
// random senders and frames, drop-n-th windows and drop-by-id/mask rules (per sender and bus-wide),
// random partial drains. Every receiver must get exactly the model's frames in the model's order, and
// the overflow counters must match. --count cases, --seed.
#include <gtest/gtest.h>

#include <deque>
#include <random>
#include <vector>

#include "hal/can/virtual_bus.hpp"
#include "support/property_args.hpp"

using stewart::can::CanFrame;
using stewart::can::VirtualBus;
using Clock = std::chrono::steady_clock;

namespace {

// Mirrors FaultInjector's drop decisions (no delays in this test).
struct ModelInjector {
  struct Rule {
    std::uint32_t id, mask;
    std::uint64_t remaining;
  };
  std::uint64_t judged = 0, from = 0, to = 0;
  std::vector<Rule> rules;

  void drop_nth(std::uint64_t n, std::uint64_t count) {
    from = judged + n;
    to = from + count;
  }
  bool judge(const CanFrame& f) {
    const std::uint64_t index = ++judged;
    if (from != 0 && index >= from && index < to) return true;
    for (auto& r : rules) {
      if (r.remaining == 0 || (f.id & r.mask) != (r.id & r.mask)) continue;
      --r.remaining;
      return true;
    }
    return false;
  }
};

std::size_t rounded_capacity(std::size_t c) {
  std::size_t s = 2;
  while (s < c) s <<= 1;
  return s;
}

}  // namespace

TEST(VirtualBusProperty, RandomSchedulesMatchTheModel) {
  const auto& args = stewart::test::property_args();
  std::mt19937_64 rng(args.seed);
  auto uniform = [&](std::uint64_t lo, std::uint64_t hi) { return lo + rng() % (hi - lo + 1); };
  for (std::uint64_t c = 0; c < args.count; ++c) {
    SCOPED_TRACE("case " + std::to_string(c) + " seed " + std::to_string(args.seed));
    VirtualBus bus;
    const std::size_t n = uniform(2, 6);
    std::vector<VirtualBus::Endpoint*> eps;
    std::vector<std::deque<CanFrame>> queues(n);
    std::vector<std::size_t> caps(n);
    std::vector<std::uint64_t> overflows(n, 0);
    std::vector<ModelInjector> tx_model(n);
    ModelInjector bus_model;
    for (std::size_t e = 0; e < n; ++e) {
      stewart::can::VirtualEndpointOptions o;
      o.rx_capacity = uniform(1, 40);
      caps[e] = rounded_capacity(o.rx_capacity);
      eps.push_back(&bus.add_endpoint({}, o));
    }
    // Drop rules: a few per sender and on the bus, on small id ranges so that they hit.
    auto add_rules = [&](stewart::can::FaultInjector& real, ModelInjector& model) {
      const auto rules = uniform(0, 2);
      for (std::uint64_t r = 0; r < rules; ++r) {
        const auto id = static_cast<std::uint32_t>(uniform(0, 15));
        const auto mask = static_cast<std::uint32_t>(uniform(0, 15));
        const auto count = uniform(1, 5);
        real.drop_matching(id, mask, count);
        model.rules.push_back({id, mask, count});
      }
    };
    for (std::size_t e = 0; e < n; ++e) add_rules(eps[e]->tx_faults(), tx_model[e]);
    add_rules(bus.faults(), bus_model);

    const auto ops = uniform(1, 300);
    for (std::uint64_t op = 0; op < ops; ++op) {
      const auto kind = uniform(0, 9);
      const std::size_t e = uniform(0, n - 1);
      if (kind < 6) {  // send
        CanFrame f;
        f.id = static_cast<std::uint32_t>(uniform(0, 15));
        f.dlc = static_cast<std::uint8_t>(uniform(0, 8));
        for (std::uint8_t i = 0; i < f.dlc; ++i) f.data[i] = static_cast<std::uint8_t>(rng());
        ASSERT_FALSE(eps[e]->send(f));
        const bool own = tx_model[e].judge(f);
        const bool wide = bus_model.judge(f);
        if (own || wide) continue;
        for (std::size_t r = 0; r < n; ++r) {
          if (r == e) continue;
          if (queues[r].size() < caps[r]) {
            queues[r].push_back(f);
          } else {
            ++overflows[r];
          }
        }
      } else if (kind < 9) {  // partial drain
        const auto k = uniform(0, 10);
        for (std::uint64_t i = 0; i < k && !queues[e].empty(); ++i) {
          CanFrame got;
          ASSERT_FALSE(eps[e]->receive(got, Clock::time_point{})) << "endpoint " << e << " lost a frame";
          ASSERT_EQ(got, queues[e].front()) << "endpoint " << e;
          queues[e].pop_front();
        }
      } else {  // new drop window on a sender or the bus
        const auto nth = uniform(1, 5), count = uniform(1, 3);
        if (rng() % 2 == 0) {
          eps[e]->tx_faults().drop_nth(nth, count);
          tx_model[e].drop_nth(nth, count);
        } else {
          bus.faults().drop_nth(nth, count);
          bus_model.drop_nth(nth, count);
        }
      }
    }
    for (std::size_t e = 0; e < n; ++e) {
      CanFrame got;
      while (!queues[e].empty()) {
        ASSERT_FALSE(eps[e]->receive(got, Clock::time_point{})) << "endpoint " << e << " lost a frame";
        ASSERT_EQ(got, queues[e].front()) << "endpoint " << e;
        queues[e].pop_front();
      }
      EXPECT_EQ(eps[e]->receive(got, Clock::time_point{}), std::errc::timed_out) << "endpoint " << e << " has extra frames";
      EXPECT_EQ(eps[e]->overflows(), overflows[e]) << "endpoint " << e;
    }
  }
}

STEWART_PROPERTY_MAIN()
