// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Throughput of the CAN bus backends: frames per second through the in-process virtual bus (same
// thread, and sender -> receiver across threads), through the candump logging decorator, and through
// SocketCAN on vcan0 where it exists (in the VM: tools/vcan-vm/vm-run.sh ... -- bench_can_bus).
#include <benchmark/benchmark.h>

#include <atomic>
#include <filesystem>
#include <thread>
#include <unistd.h>

#include "hal/can/logging_bus.hpp"
#include "hal/can/socketcan_bus.hpp"
#include "hal/can/virtual_bus.hpp"

using stewart::can::CanFrame;
using Clock = std::chrono::steady_clock;

namespace {

CanFrame pdo() {
  CanFrame f;
  f.id = 0x201;
  f.dlc = 6;
  f.data = {0x0F, 0, 1, 2, 3, 4, 0, 0};
  return f;
}

// One send + one receive on the same thread (the master's pattern within a cycle).
void BM_VirtualBusSendReceive(benchmark::State& state) {
  stewart::can::VirtualBus bus;
  auto& a = bus.add_endpoint();
  auto& b = bus.add_endpoint();
  const CanFrame f = pdo();
  CanFrame in;
  for (auto _ : state) {
    (void)a.send(f);
    (void)b.receive(in, Clock::time_point{});
    benchmark::DoNotOptimize(in);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_VirtualBusSendReceive);

// One sender fanning out to n receivers (a SYNC reaching six drives and a logger).
void BM_VirtualBusFanOut(benchmark::State& state) {
  stewart::can::VirtualBus bus;
  auto& tx = bus.add_endpoint();
  std::vector<stewart::can::VirtualBus::Endpoint*> rx;
  for (int i = 0; i < state.range(0); ++i) rx.push_back(&bus.add_endpoint());
  const CanFrame f = pdo();
  CanFrame in;
  for (auto _ : state) {
    (void)tx.send(f);
    for (auto* r : rx) (void)r->receive(in, Clock::time_point{});
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_VirtualBusFanOut)->Arg(7);

// Sender thread -> receiver thread sleeping in receive() (eventfd wake-ups included).
void BM_VirtualBusAcrossThreads(benchmark::State& state) {
  stewart::can::VirtualBus bus;
  auto& tx = bus.add_endpoint();
  auto& rx = bus.add_endpoint();
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> received{0};
  std::thread consumer([&] {
    CanFrame in;
    while (!stop.load(std::memory_order_relaxed)) {
      if (!rx.receive(in, Clock::now() + std::chrono::milliseconds(20))) received.fetch_add(1, std::memory_order_relaxed);
    }
  });
  const CanFrame f = pdo();
  std::uint64_t sent = 0;
  for (auto _ : state) {
    while (rx.pending() > 512) std::this_thread::yield();  // do not measure overflow
    (void)tx.send(f);
    ++sent;
  }
  while (received.load() + rx.overflows() < sent) std::this_thread::yield();
  stop = true;
  consumer.join();
  state.SetItemsProcessed(static_cast<std::int64_t>(received.load()));
}
BENCHMARK(BM_VirtualBusAcrossThreads)->UseRealTime();

void BM_LoggingBusSend(benchmark::State& state) {
  const auto path = std::filesystem::temp_directory_path() / ("stewart-bench-" + std::to_string(::getpid()) + ".log");
  stewart::can::VirtualBus bus;
  auto& a = bus.add_endpoint();
  auto& b = bus.add_endpoint();
  {
    stewart::can::CandumpLoggingBus logged(a, path.string());
    const CanFrame f = pdo();
    CanFrame in;
    for (auto _ : state) {
      (void)logged.send(f);
      (void)b.receive(in, Clock::time_point{});
    }
    state.counters["dropped"] = static_cast<double>(logged.dropped());
    state.SetItemsProcessed(state.iterations());
  }
  std::filesystem::remove(path);
}
BENCHMARK(BM_LoggingBusSend);

void BM_SocketCanVcanSendReceive(benchmark::State& state) {
  const std::string why = stewart::can::SocketCanBus::probe("vcan0");
  if (!why.empty()) {
    state.SkipWithError(("vcan0 not usable: " + why).c_str());
    return;
  }
  stewart::can::SocketCanBus a("vcan0"), b("vcan0");
  const CanFrame f = pdo();
  CanFrame in;
  for (auto _ : state) {
    (void)a.send(f);
    (void)b.receive(in, Clock::now() + std::chrono::seconds(1));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SocketCanVcanSendReceive);

}  // namespace

BENCHMARK_MAIN();
