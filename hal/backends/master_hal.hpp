// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The ActuatorHal of both backends: the CiA 402 master (hal/canopen) in front of six drives on a CAN
// bus. The backends differ only in what is behind the bus: real drives on SocketCAN (CanopenHal) or the
// simulated drives (VirtualHal). The cycle calls forward to Master::cycle_read / cycle_write with the
// steady clock; lifecycle calls catch CanopenError and keep its reason for last_error().
// In front of the master sits the HAL's last line (CommandGuard): a command outside the stroke or a
// step above the velocity limit never reaches the bus, latches an alarm on its leg and quick-stops.
// A drive that rebooted is configured again on the HAL's own worker thread after request_fault_reset():
// the loop thread hands the master over (an atomic flag, never a lock), reports `reconfiguring` and
// skips the cyclic exchange until the worker hands it back. `home-drives` (request_homing) runs the
// CiA 402 homing on the same worker the same way (the master runs its own cycle meanwhile).

#include <atomic>
#include <chrono>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <thread>

#include "hal/actuator_hal.hpp"
#include "hal/canopen/master.hpp"
#include "hal/command_guard.hpp"
#include "hal/supervision_config.hpp"

namespace stewart::hal {

class MasterHal : public ActuatorHal {
 public:
  ~MasterHal() override;

  /// Set-up, before configure(): the supervision limits (rig stroke and velocity included) and the
  /// loop period [s] the step check uses.
  void set_supervision(const SupervisionConfig& supervision, double period);
  /// Set-up: the time source of the cycle calls (default: the steady clock). Tests run the loop on a
  /// manual clock with it; it must be RT-safe.
  void set_cycle_clock(std::function<std::chrono::steady_clock::time_point()> clock) {
    clock_ = std::move(clock);
  }

  Result configure() override;
  Result activate() override;
  Result deactivate() override;

  void request_enable(const LegVector& hold) noexcept override;
  void request_disable() noexcept override { master_->request_disable(); }
  void request_quick_stop() noexcept override { master_->request_quick_stop(); }
  void request_fault_reset() noexcept override;
  /// Hands the master to the worker thread, which runs Master::home_drives(); read() reports `homing`
  /// and the drives' reference states meanwhile. False with absolute encoders or while the worker runs.
  bool request_homing() noexcept override;

  Result read(ActuatorFeedback& feedback) noexcept override;
  Result write(const ActuatorCommand& command) noexcept override;
  const LegVector& sent_targets() const noexcept override { return sent_targets_; }

  std::string last_error() const override;
  const char* backend_name() const noexcept override { return name_.c_str(); }

  /// The master (set-up thread or loop thread only, like the master itself).
  const canopen::Master& master() const noexcept { return *master_; }

 protected:
  explicit MasterHal(std::string name) : name_(std::move(name)) {}
  /// Set-up, called by the backend's constructor once its bus exists. Throws CanopenError (bus load).
  void init_master(can::CanBus& bus, const canopen::CanopenConfig& config, canopen::MasterHooks hooks = {});
  /// Joins the reconfiguration worker (a derived destructor calls it before its bus goes away).
  void stop_worker() noexcept;
  /// Runs after every cycle_write on the loop thread (the in-process simulation steps its drives here).
  virtual void after_write(std::chrono::steady_clock::time_point now) noexcept { (void)now; }

  std::unique_ptr<canopen::Master> master_;
  std::string name_;
  std::string setup_error_;  // lifecycle failures (set-up thread)
  bool active_ = false;

 private:
  /// Who may touch the master: the loop thread, or the worker while it configures a rebooted drive.
  enum Owner : int { kLoop, kWorker };
  void worker_main() noexcept;

  std::function<std::chrono::steady_clock::time_point()> clock_ = [] {
    return std::chrono::steady_clock::now();
  };
  CommandGuard guard_;
  LegAlarm guard_alarm_{};  // loop thread
  std::size_t guard_leg_ = 0;
  ActuatorFeedback last_feedback_{};    // loop thread: what read() reports while the worker owns the master
  LegVector sent_targets_ = LegVector::Constant(std::numeric_limits<double>::quiet_NaN());  // loop thread [m]
  bool reconfigure_requested_ = false;  // loop thread
  bool homing_requested_ = false;       // loop thread
  /// What the worker does once it owns the master.
  enum Task : int { kReconfigure, kHome };
  std::atomic<int> task_{kReconfigure};
  std::atomic<int> owner_{kLoop};
  std::atomic<bool> worker_stop_{false};
  std::string worker_error_;  // written by the worker while it owns the master, read after hand-back
  std::thread worker_;
};

}  // namespace stewart::hal
