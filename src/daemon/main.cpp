// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// stewartd: the motion controller daemon. Start-up (config, rig model, HAL), then three threads: the
// 500 Hz loop (RT), the command server, and housekeeping (loop log events, recorder, systemd watchdog).
// The main thread waits for SIGTERM / SIGINT and runs the orderly shutdown: stop on the path, disable
// the drives, deactivate the HAL, exit 0.

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#ifdef STEWART_HAVE_SYSTEMD
#include <systemd/sd-daemon.h>
#endif

#include "daemon/command_server.hpp"
#include "daemon/controller.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/loop_thread.hpp"
#include "daemon/rig_model.hpp"
#include "daemon/service.hpp"
#include "daemon/udp_receiver.hpp"
#include "hal/backends/canopen_hal.hpp"
#include "hal/backends/virtual_hal.hpp"
#include "hal/can/socketcan_bus.hpp"
#include "hal/can/virtual_bus.hpp"
#include "hal/canopen/bus_probe.hpp"
#include "hal/position_plausibility.hpp"
#include "hal/virtual/simulated_drive_set.hpp"

namespace {

using namespace stewart;
using namespace stewart::daemon;

double to_ms(std::int64_t ns) { return static_cast<double>(ns) * 1e-6; }

void notify(const char* state) {
#ifdef STEWART_HAVE_SYSTEMD
  sd_notify(0, state);
#else
  (void)state;
#endif
}

/// Watchdog interval from systemd (0 = not asked for).
std::chrono::microseconds watchdog_interval() {
#ifdef STEWART_HAVE_SYSTEMD
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) return std::chrono::microseconds(usec);
#endif
  return std::chrono::microseconds(0);
}

void setup_logging(const std::string& level) {
  auto logger = spdlog::stderr_color_mt("stewartd");
  // Under systemd, journald adds its own timestamps.
  logger->set_pattern(std::getenv("JOURNAL_STREAM") != nullptr ? "%^%l%$: %v" : "[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(level));
  spdlog::flush_on(spdlog::level::warn);
}

std::unique_ptr<hal::MasterHal> make_hal(const DeploymentConfig& config) {
  std::unique_ptr<hal::MasterHal> hal;
  if (config.backend == Backend::kCanopen) {
    hal = std::make_unique<hal::CanopenHal>(config.canopen);
  } else {
    hal = std::make_unique<hal::VirtualHal>(config.canopen, config.simulation);
  }
  hal->set_supervision(config.supervision, config.daemon.period);
  return hal;
}

/// The controller's own engage / park moves, validated once (the planner checks the actual path from
/// wherever the platform is when it adopts them).
planner::PreparedMove prepare_sequence_move(const planner::Planner& planner, const char* key, const Pose& pose,
                                            double duration, double limit_scale, std::uint64_t id) {
  planner::MoveRequest request;
  request.pose = pose;
  request.duration = duration;
  request.limit_scale = limit_scale;
  request.id = id;
  auto checked = planner.validate_move(request, pose);
  if (!checked.ok()) throw std::runtime_error(fmt::format("{}: {}", key, checked.reason));
  return checked.value;
}

/// Absolute encoders: the lengths read at configuration must give a plausible pose before anything is
/// enabled (else the daemon refuses to start). Incremental encoders: enable waits for home-drives.
bool check_position_reference(const DeploymentConfig& config, const DeploymentModel& model,
                              const hal::MasterHal& hal) {
  if (config.canopen.reference.encoder == canopen::EncoderKind::kIncremental) {
    spdlog::warn("position reference: incremental encoders, not homed: enable and motion are refused until "
                 "home-drives has run");
    return true;
  }
  LegVector lengths;
  for (std::size_t i = 0; i < kLegs; ++i) {
    lengths[static_cast<Eigen::Index>(i)] = hal.master().drive(i).actual_position;
  }
  const auto result = hal::check_absolute_positions(lengths, model.kinematics, &model.map,
                                                    model.kinematics.geometry().neutral_pose);
  if (!result.ok) {
    spdlog::error("position reference: {}", result.message);
    return false;
  }
  spdlog::info("position reference: absolute encoders, the six lengths give the pose "
               "[{:.4f}, {:.4f}, {:.4f} m] inside the workspace",
               result.pose[0], result.pose[1], result.pose[2]);
  return true;
}

int run(const DeploymentConfig& config, DeploymentModel& model) {
  // Signals are taken synchronously by the main thread; every thread started below inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  auto hal = make_hal(config);
  auto commands = std::make_unique<CommandQueue>();
  auto acks = std::make_unique<AckQueue>();
  auto telemetry = std::make_unique<Seqlock<Telemetry>>();
  auto log = std::make_unique<RtLog>();
  Recorder recorder;

  ControllerSettings settings;
  settings.period = config.daemon.period;
  settings.stream_timeout = config.daemon.stream_timeout;
  settings.enable_timeout = config.daemon.enable_timeout;
  settings.shutdown_timeout = config.daemon.shutdown_timeout;
  settings.overrun_cycles = config.supervision.overrun_cycles;
  settings.neutral_pose = config.motion.frame.neutral;
  settings.input_lost_hold = config.motion.input_lost_hold;
  settings.input_lost = config.motion.input_lost;
  settings.neutral_move = prepare_sequence_move(*model.planner, "motion.frame.neutral", config.motion.frame.neutral,
                                                config.daemon.home_duration, 1.0, kNeutralMoveId);
  settings.park_move = prepare_sequence_move(*model.planner, "motion.park", config.motion.park_pose, 0.0,
                                             config.motion.park_limit_fraction, kParkMoveId);
  auto controller = std::make_unique<Controller>(settings, *hal, *model.planner, *commands, *acks, *telemetry, *log,
                                                 recorder);
  controller->set_fault_injection(dynamic_cast<hal::FaultInjection*>(hal.get()));
  const auto period_ns = static_cast<std::int64_t>(std::llround(config.daemon.period * 1e9));
  LoopThread loop(period_ns, *controller, config.daemon.realtime);

  RealtimeOutcome realtime;
  Service::Context context;
  context.config = &config;
  context.planner = model.planner.get();
  context.streams = &model.streams;
  context.commands = commands.get();
  context.acks = acks.get();
  context.telemetry = telemetry.get();
  context.recorder = &recorder;
  context.realtime = &realtime;
  context.backend = hal->backend_name();
  // The UDP input, when configured: its own queue into the loop and its own thread.
  auto udp_queue = std::make_unique<CommandQueue>();
  std::unique_ptr<UdpReceiver> udp;
  const PivotFrame udp_frame(config.motion.frame);
  if (config.udp.enabled) {
    UdpReceiver::Context udp_context;
    udp_context.config = &config.udp;
    udp_context.planner = model.planner.get();
    udp_context.telemetry = telemetry.get();
    udp_context.queue = udp_queue.get();
    udp_context.frame = &udp_frame;
    udp_context.stream_timeout = config.daemon.stream_timeout;
    udp = std::make_unique<UdpReceiver>(udp_context);
    try {
      udp->open();
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return 1;
    }
    controller->attach_input(*udp_queue);
    context.udp = &udp->counters();
  }
  Service service(context);
  CommandServer server(config.daemon.server, service);
  service.attach(&server.counters());
  try {
    server.open();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  // The drives' heartbeat consumers run from activate() on: start the loop right after it.
  spdlog::info("HAL {}: configuring the drives", hal->backend_name());
  if (hal->configure() != hal::Result::kOk || hal->activate() != hal::Result::kOk) {
    spdlog::error("HAL {}: {}", hal->backend_name(), hal->last_error());
    hal->deactivate();
    return 1;
  }
  if (!check_position_reference(config, model, *hal)) {
    hal->deactivate();
    return 1;
  }
  const auto load = canopen::compute_bus_load(config.canopen.bus_load_input());
  spdlog::info("HAL {}: drives operational (disabled); bus load {:.1f} % at {} us", hal->backend_name(),
               load.total * 100, config.canopen.cycle_us);

  realtime = loop.start();
  for (const auto& warning : realtime.warnings) {
    if (config.daemon.realtime.required) {
      spdlog::error("realtime: {} (daemon.realtime.required is true)", warning);
    } else {
      spdlog::warn("realtime: {}", warning);
    }
  }
  if (config.daemon.realtime.required && !realtime.warnings.empty()) {
    // The drives are still disabled: stop the loop and leave them so.
    spdlog::error("realtime set-up failed and is required here: not running the loop");
    loop.request_stop();
    loop.join();
    server.close();
    hal->deactivate();
    return 1;
  }
  spdlog::info("loop running at {:.0f} Hz (SCHED_FIFO {}, mlockall {}, pinned {})", 1.0 / config.daemon.period,
               realtime.fifo ? "yes" : "no", realtime.memory_locked ? "yes" : "no", realtime.pinned ? "yes" : "no");

  std::thread server_thread([&] { server.run(); });
  std::thread udp_thread;
  if (udp) {
    udp_thread = std::thread([&] { udp->run(); });
    spdlog::info("UDP input: {}:{}, format {}, {} allowed source network(s), at most {} packets/s{}", config.udp.bind,
                 config.udp.port, inputs::to_string(config.udp.format), config.udp.allow.size(),
                 config.udp.max_rate_hz, config.udp.engage_park ? ", engage/park allowed" : "");
  }

  std::atomic<bool> housekeeping_stop{false};
  const auto watchdog = config.daemon.watchdog ? watchdog_interval() : std::chrono::microseconds(0);
  std::thread housekeeping([&] {
    auto last_ping = std::chrono::steady_clock::now();
    std::uint64_t last_cycles = loop.cycles();
    while (!housekeeping_stop.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      log->drain();
      recorder.drain();
      const auto now = std::chrono::steady_clock::now();
      if (watchdog.count() > 0 && now - last_ping >= watchdog / 4) {
        // Only a loop that still advances keeps the watchdog quiet: a stuck loop gets the daemon restarted.
        const std::uint64_t cycles = loop.cycles();
        if (cycles != last_cycles) notify("WATCHDOG=1");
        last_cycles = cycles;
        last_ping = now;
      }
    }
    log->drain();
  });

  notify("READY=1\nSTATUS=loop running, drives disabled");
  spdlog::info("ready: command socket {}", config.daemon.server.socket_path);

  // Wait for SIGTERM / SIGINT (or the loop ending by itself).
  int signal_number = 0;
  while (signal_number == 0 && !loop.finished()) {
    timespec timeout{0, 100'000'000};
    const int s = sigtimedwait(&signals, nullptr, &timeout);
    if (s > 0) signal_number = s;
  }
  if (signal_number != 0) spdlog::info("{}: stopping on the path, then disabling the drives", strsignal(signal_number));
  notify("STOPPING=1\nSTATUS=stopping");
  controller->request_shutdown();
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration<double>(config.daemon.shutdown_timeout + 1.0);
  while (!loop.finished() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const bool clean = loop.finished();
  loop.request_stop();
  loop.join();
  server.request_stop();
  server_thread.join();
  if (udp) {
    udp->request_stop();
    udp_thread.join();
    udp->close();
  }
  server.close();
  const Telemetry last = telemetry->load();
  if (last.fault != FaultReason::kNone) {
    spdlog::warn("fault latched at exit: {} (drive {}); HAL: {}", to_string(last.fault), last.fault_drive,
                 hal->last_error());
  }
  hal->deactivate();
  const std::uint64_t rows = recorder.stop();
  housekeeping_stop = true;
  housekeeping.join();
  if (rows > 0) spdlog::info("recorder: {} rows written", rows);
  spdlog::info("loop: {} cycles, {} overruns, lateness p50/p99/max {:.3f}/{:.3f}/{:.3f} ms, compute p50/p99/max "
               "{:.3f}/{:.3f}/{:.3f} ms",
               last.timing.cycles, last.timing.overruns, to_ms(last.timing.lateness_p50), to_ms(last.timing.lateness_p99),
               to_ms(last.timing.lateness_max), to_ms(last.timing.compute_p50), to_ms(last.timing.compute_p99),
               to_ms(last.timing.compute_max));
  if (!clean) {
    spdlog::error("shutdown did not complete within {} s; drives deactivated anyway", config.daemon.shutdown_timeout);
    return 1;
  }
  spdlog::info("stopped cleanly");
  return 0;
}

/// --probe-bus: reads what answers on the configured bus (read-only SDO) and prints it; exit 0 when every
/// drive answers and matches the config. The virtual backend probes its simulated drives (on the
/// configured interface when it exists, else on the in-process bus).
int probe_configured_bus(const DeploymentConfig& config) {
  const auto& c = config.canopen;
  const std::chrono::milliseconds listen{3 * c.drive_heartbeat_ms + 20};
  canopen::ProbeResult result;
  const bool interface_exists = can::SocketCanBus::probe(c.interface).empty();
  if (config.backend == Backend::kCanopen || interface_exists) {
    std::unique_ptr<can::SocketCanBus> drive_socket;
    std::unique_ptr<sim::SimulatedDriveSet> drives;
    if (config.backend == Backend::kVirtual) {
      drive_socket = std::make_unique<can::SocketCanBus>(c.interface);
      drives = std::make_unique<sim::SimulatedDriveSet>(*drive_socket, c, config.simulation);
      drives->start();
    }
    can::SocketCanBus bus(c.interface);
    result = canopen::probe_bus(bus, c, listen);
  } else {
    can::VirtualBus bus("virtual");
    auto& master_end = bus.add_endpoint("probe");
    sim::SimulatedDriveSet drives(bus.add_endpoint("drives"), c, config.simulation);
    drives.power_on(std::chrono::steady_clock::now());
    canopen::ProbeHooks hooks;
    hooks.wait = [&](std::chrono::steady_clock::time_point deadline) {
      drives.step(std::chrono::steady_clock::now());
      std::this_thread::sleep_until(std::min(deadline, std::chrono::steady_clock::now() + std::chrono::microseconds(200)));
    };
    result = canopen::probe_bus(master_end, c, listen, hooks);
  }
  std::printf("bus probe of %s (%s backend):\n%s", c.interface.c_str(), to_string(config.backend),
              canopen::format_probe(result).c_str());
  return result.ok() ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stewartd: motion controller daemon for electric-cylinder Stewart platforms"};
  std::string config_path = "config/stewartd-virtual.yaml";
  std::string socket;
  std::string log_level;
  bool check_config = false;
  app.add_option("-c,--config", config_path, "deployment config (YAML)")->capture_default_str();
  app.add_option("--socket", socket, "command socket path (overrides daemon.socket)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error (overrides daemon.log_level)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_flag("--check-config", check_config, "validate the config, print the derived figures and exit");
  bool probe_bus = false;
  app.add_flag("--probe-bus", probe_bus,
               "with --check-config: read what answers on the CAN bus (identity, state; no writes) and compare it "
               "with the config; exit 3 on a mismatch");
  app.set_version_flag("--version", std::string("stewartd ") + STEWARTD_VERSION);
  CLI11_PARSE(app, argc, argv);

  DeploymentConfig config;
  try {
    config = load_deployment_config(config_path, socket);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stewartd: invalid configuration: %s\n", e.what());
    return 2;
  }
  setup_logging(log_level.empty() ? config.daemon.log_level : log_level);
  try {
    spdlog::info("stewartd {}: config {}, rig {}", STEWARTD_VERSION, config.file, config.rig_file);
    DeploymentModel model(config);
    if (check_config) {
      std::fputs(check_config_report(config, model).c_str(), stdout);
      std::puts("configuration OK");
      return probe_bus ? probe_configured_bus(config) : 0;
    }
    return run(config, model);
  } catch (const std::exception& e) {
    if (check_config) {
      std::fprintf(stderr, "stewartd: invalid configuration: %s\n", e.what());
      return 2;
    }
    spdlog::critical("{}", e.what());
    return 1;
  }
}
