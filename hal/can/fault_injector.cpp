// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/can/fault_injector.hpp"

#include <stdexcept>

namespace stewart::can {

void FaultInjector::drop_nth(std::uint64_t n, std::uint64_t count) noexcept {
  if (n == 0 || count == 0) {
    drop_from_.store(0, std::memory_order_relaxed);
    return;
  }
  const std::uint64_t first = judged_.load(std::memory_order_relaxed) + n;
  drop_to_.store(count > kUnlimited - first ? kUnlimited : first + count, std::memory_order_relaxed);
  drop_from_.store(first, std::memory_order_release);
}

FaultInjector::Rule& FaultInjector::claim_rule() {
  for (Rule& rule : rules_) {
    std::uint8_t expected = kFree;
    if (rule.kind.compare_exchange_strong(expected, kClaimed, std::memory_order_acq_rel)) return rule;
  }
  throw std::length_error("FaultInjector: all " + std::to_string(kMaxRules) +
                          " fault rules are in use; call clear() first");
}

void FaultInjector::drop_matching(std::uint32_t id, std::uint32_t mask, std::uint64_t count) {
  if (count == 0) return;
  Rule& rule = claim_rule();
  rule.id.store(id, std::memory_order_relaxed);
  rule.mask.store(mask, std::memory_order_relaxed);
  rule.remaining.store(count, std::memory_order_relaxed);
  rule.kind.store(kDrop, std::memory_order_release);
}

void FaultInjector::delay_matching(std::uint32_t id, std::uint32_t mask, std::chrono::microseconds delay) {
  if (delay.count() <= 0) {
    throw std::invalid_argument("FaultInjector::delay_matching: delay must be > 0 us, got " +
                                std::to_string(delay.count()));
  }
  Rule& rule = claim_rule();
  rule.id.store(id, std::memory_order_relaxed);
  rule.mask.store(mask, std::memory_order_relaxed);
  rule.delay_ns.store(std::chrono::nanoseconds(delay).count(), std::memory_order_relaxed);
  rule.kind.store(kDelay, std::memory_order_release);
}

void FaultInjector::clear() noexcept {
  drop_from_.store(0, std::memory_order_relaxed);
  for (Rule& rule : rules_) rule.kind.store(kFree, std::memory_order_release);
}

FaultVerdict FaultInjector::judge(const CanFrame& frame) noexcept {
  FaultVerdict verdict;
  const std::uint64_t index = judged_.fetch_add(1, std::memory_order_relaxed) + 1;
  const std::uint64_t from = drop_from_.load(std::memory_order_acquire);
  if (from != 0 && index >= from && index < drop_to_.load(std::memory_order_relaxed)) verdict.drop = true;

  for (Rule& rule : rules_) {
    if (verdict.drop) break;
    const std::uint8_t kind = rule.kind.load(std::memory_order_acquire);
    if (kind != kDrop && kind != kDelay) continue;
    const std::uint32_t mask = rule.mask.load(std::memory_order_relaxed);
    if ((frame.id & mask) != (rule.id.load(std::memory_order_relaxed) & mask)) continue;
    if (kind == kDelay) {
      const std::chrono::nanoseconds d{rule.delay_ns.load(std::memory_order_relaxed)};
      if (d > verdict.delay) verdict.delay = d;
      continue;
    }
    // Drop rule: consume one of its remaining frames (kUnlimited never runs out).
    std::uint64_t left = rule.remaining.load(std::memory_order_relaxed);
    while (left != 0) {
      const std::uint64_t next = left == kUnlimited ? left : left - 1;
      if (rule.remaining.compare_exchange_weak(left, next, std::memory_order_relaxed)) {
        verdict.drop = true;
        if (next == 0) {
          std::uint8_t expected = kDrop;
          rule.kind.compare_exchange_strong(expected, kFree, std::memory_order_acq_rel);
        }
        break;
      }
    }
  }
  if (verdict.drop) {
    verdict.delay = std::chrono::nanoseconds{0};
    dropped_.fetch_add(1, std::memory_order_relaxed);
  } else if (verdict.delay.count() > 0) {
    delayed_.fetch_add(1, std::memory_order_relaxed);
  }
  return verdict;
}

}  // namespace stewart::can
