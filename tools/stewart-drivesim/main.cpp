// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// stewart-drivesim: the six simulated CiA 402 drives of a rig on a SocketCAN interface (vcan0 in
// tests, or a real bus for a bench master), so that stewartd or can-utils can talk to them as to real
// drives. Node ids and units come from the `canopen:` section of a config file, the servo model and
// the rest of the drives' behaviour from its `simulation:` section (hal/virtual/simulation_config.hpp).
// Faults are injected with commands on stdin (see `help`), or SIGUSR1 (fault every drive now).
// `--legs 2` (or `0,3,5`) serves only those legs' drives: six processes with one leg each give every drive
// its own thread, socket and timers, as six drives on a rig run on their own.

#include <poll.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <stdexcept>
#include <iostream>
#include <optional>
#include <string>

#include "drivesim_commands.hpp"
#include "hal/can/socketcan_bus.hpp"
#include "hal/canopen/canopen_config.hpp"
#include "hal/virtual/simulated_drive_set.hpp"
#include "hal/virtual/simulation_config.hpp"
#include "stewart/config/config_node.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_fault = 0;
void on_stop(int) { g_stop = 1; }
void on_fault(int) { g_fault = 1; }

/// The section at a dotted path ("canopen", "hal.canopen").
stewart::ConfigNode section_at(const stewart::ConfigNode& root, const std::string& path) {
  stewart::ConfigNode node = root;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    node = node.at(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return node;
}

/// The section at a dotted path, or nothing when its last key is absent (an optional section).
std::optional<stewart::ConfigNode> section_if_any(const stewart::ConfigNode& root, const std::string& path) {
  const std::size_t dot = path.rfind('.');
  const stewart::ConfigNode parent = dot == std::string::npos ? root : section_at(root, path.substr(0, dot));
  return parent.find(dot == std::string::npos ? path : path.substr(dot + 1));
}

/// `--legs` "0,3,5" -> the served legs; throws std::invalid_argument naming the bad item.
stewart::sim::ServedLegs parse_legs(const std::string& list) {
  stewart::sim::ServedLegs served{};
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = list.find(',', start);
    const std::string item = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.size() != 1 || item[0] < '0' || item[0] >= static_cast<char>('0' + stewart::kLegs)) {
      throw std::invalid_argument("--legs '" + list + "': '" + item + "' is not a leg 0..5");
    }
    const auto leg = static_cast<std::size_t>(item[0] - '0');
    if (served[leg]) throw std::invalid_argument("--legs '" + list + "': leg " + item + " twice");
    served[leg] = true;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return served;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Six simulated CiA 402 drives on a SocketCAN interface"};
  std::string config_path;
  std::string section = "canopen";
  std::string simulation_section = "simulation";
  std::string interface;
  std::string legs = "0,1,2,3,4,5";
  bool quiet = false;
  app.add_option("-c,--config", config_path, "YAML config with a canopen section (default: nodes 1..6, defaults)");
  app.add_option("-s,--section", section, "dotted path of the canopen section in the config")->capture_default_str();
  app.add_option("--simulation-section", simulation_section,
                 "dotted path of the simulation section in the config (optional there; defaults when absent)")
      ->capture_default_str();
  app.add_option("-i,--interface", interface, "SocketCAN interface (default: the config's canopen.interface)");
  app.add_option("--legs", legs, "comma-separated legs whose drives this process runs (the others stay absent)")
      ->capture_default_str();
  app.add_flag("-q,--quiet", quiet, "no prompt or banner (for scripts)");
  CLI11_PARSE(app, argc, argv);

  stewart::canopen::CanopenConfig config;
  stewart::sim::SimulationConfig simulation;
  stewart::sim::ServedLegs served{};
  try {
    served = parse_legs(legs);
    if (!config_path.empty()) {
      const stewart::ConfigNode root = stewart::ConfigNode::load_file(config_path);
      config = stewart::canopen::parse_canopen_config(section_at(root, section));
      if (const auto node = section_if_any(root, simulation_section))
        simulation = stewart::sim::parse_simulation_config(*node);
    }
  } catch (const std::exception& e) {
    std::cerr << "stewart-drivesim: " << e.what() << "\n";
    return 2;
  }
  if (!interface.empty()) config.interface = interface;

  std::unique_ptr<stewart::can::SocketCanBus> bus;
  try {
    bus = std::make_unique<stewart::can::SocketCanBus>(config.interface);
  } catch (const std::exception& e) {
    std::cerr << "stewart-drivesim: cannot open CAN interface '" << config.interface << "': " << e.what() << "\n";
    return 2;
  }

  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  std::signal(SIGUSR1, on_fault);
  stewart::sim::SimulatedDriveSet drives(*bus, config, simulation, served);
  drives.start();
  if (!quiet) {
    std::cout << "stewart-drivesim: " << std::count(served.begin(), served.end(), true) << " drive(s) (nodes";
    for (std::size_t i = 0; i < stewart::kLegs; ++i) {
      if (served[i]) std::cout << ' ' << static_cast<int>(config.drives[i].node_id);
    }
    std::cout << ") on " << config.interface << "; type help\n" << std::flush;
  }

  bool stdin_open = true;
  // Bytes read from stdin but not yet run. Read with read(2), not std::cin: several commands written at
  // once arrive in one read, and a line left in a stream buffer would wait for the next input to be seen
  // by poll (e.g. "power 3 off" and "power 3 on" in one write).
  std::string pending;
  while (!g_stop) {
    if (g_fault) {
      g_fault = 0;
      for (std::size_t i = 0; i < stewart::kLegs; ++i) {
        if (served[i]) drives.fault_now(i, 0x1000);
      }
      std::cout << "SIGUSR1: fault injected on every drive\n" << std::flush;
    }
    std::string line;
    if (const auto nl = pending.find('\n'); nl != std::string::npos) {
      line = pending.substr(0, nl);
      pending.erase(0, nl + 1);
    } else if (!stdin_open) {
      if (pending.empty()) {
        ::pause();  // keep running until a signal, e.g. when started in the background
        continue;
      }
      line.swap(pending);  // a last line without its newline
    } else {
      pollfd pfd{STDIN_FILENO, POLLIN, 0};
      if (::poll(&pfd, 1, 200) <= 0) continue;
      char buffer[4096];
      const ssize_t n = ::read(STDIN_FILENO, buffer, sizeof buffer);
      if (n <= 0) {
        stdin_open = false;
      } else {
        pending.append(buffer, static_cast<std::size_t>(n));
      }
      continue;
    }
    const auto reply = stewart::sim::run_drivesim_command(drives, line);
    if (reply.quit) break;
    if (!reply.text.empty()) (reply.ok ? std::cout : std::cerr) << (reply.ok ? "" : "error: ") << reply.text << "\n";
    std::cout << std::flush;
  }
  drives.stop();
  return 0;
}
