// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/backends/master_hal.hpp"

#include <spdlog/spdlog.h>

namespace stewart::hal {

MasterHal::~MasterHal() { stop_worker(); }

void MasterHal::init_master(can::CanBus& bus, const canopen::CanopenConfig& config, canopen::MasterHooks hooks) {
  master_ = std::make_unique<canopen::Master>(bus, config, std::move(hooks));
}

void MasterHal::set_supervision(const SupervisionConfig& supervision, double period) {
  master_->set_supervision(supervision);
  guard_ = CommandGuard(supervision, period);
}

Result MasterHal::configure() {
  try {
    master_->configure();
    return Result::kOk;
  } catch (const std::exception& e) {
    setup_error_ = std::string("configure: ") + e.what();
    return Result::kError;
  }
}

Result MasterHal::activate() {
  try {
    master_->activate();
    active_ = true;
  } catch (const std::exception& e) {
    setup_error_ = std::string("activate: ") + e.what();
    return Result::kError;
  }
  if (!worker_.joinable()) {
    worker_stop_.store(false);
    worker_ = std::thread([this] { worker_main(); });
  }
  return Result::kOk;
}

Result MasterHal::deactivate() {
  stop_worker();
  if (!active_) return Result::kOk;
  master_->deactivate();
  active_ = false;
  return Result::kOk;
}

void MasterHal::stop_worker() noexcept {
  worker_stop_.store(true);
  if (master_) master_->abort_homing();  // a homing run ends at its next cycle
  if (worker_.joinable()) worker_.join();
  owner_.store(kLoop);
}

void MasterHal::worker_main() noexcept {
  while (!worker_stop_.load(std::memory_order_relaxed)) {
    if (owner_.load(std::memory_order_acquire) != kWorker) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    const bool home = task_.load(std::memory_order_acquire) == kHome;
    try {
      if (home) {
        master_->home_drives();
      } else {
        master_->reconfigure_rebooted();
      }
      worker_error_.clear();
    } catch (const std::exception& e) {
      worker_error_ = std::string(home ? "home-drives: " : "reconfigure: ") + e.what();
      spdlog::error("HAL {}: {}", name_, worker_error_);
    }
    owner_.store(kLoop, std::memory_order_release);
  }
}

void MasterHal::request_enable(const LegVector& hold) noexcept {
  // The master commands each drive's actual position until it is enabled, so `hold` is implied.
  (void)hold;
  master_->request_enable();
}

void MasterHal::request_fault_reset() noexcept {
  guard_alarm_ = {};
  master_->request_fault_reset();
  // A drive that rebooted lost its configuration: the worker sets it up again before the reset runs.
  if (owner_.load(std::memory_order_acquire) == kLoop && master_->needs_reconfigure() && worker_.joinable()) {
    reconfigure_requested_ = true;
  }
}

bool MasterHal::request_homing() noexcept {
  if (master_->config().reference.encoder != canopen::EncoderKind::kIncremental || !worker_.joinable() ||
      owner_.load(std::memory_order_acquire) != kLoop || reconfigure_requested_ || homing_requested_) {
    return false;
  }
  homing_requested_ = true;
  return true;
}

Result MasterHal::read(ActuatorFeedback& feedback) noexcept {
  if (reconfigure_requested_ || homing_requested_) {
    task_.store(reconfigure_requested_ ? kReconfigure : kHome, std::memory_order_release);
    reconfigure_requested_ = homing_requested_ = false;
    owner_.store(kWorker, std::memory_order_release);
  }
  if (owner_.load(std::memory_order_acquire) != kLoop) {
    feedback = last_feedback_;
    const bool home = task_.load(std::memory_order_acquire) == kHome;
    feedback.reconfiguring = !home;
    feedback.homing = home;
    for (std::size_t i = 0; i < kLegs; ++i) feedback.reference[i] = master_->reference(i);  // atomics
    feedback.referenced = !home && last_feedback_.referenced;
    return Result::kOk;
  }
  const auto result = master_->cycle_read(clock_());
  master_->fill_feedback(feedback);
  feedback.reconfiguring = false;
  if (guard_alarm_) {
    if (!feedback.alarm[guard_leg_]) feedback.alarm[guard_leg_] = guard_alarm_;
    feedback.any_fault = true;
  }
  last_feedback_ = feedback;
  return result == canopen::CycleResult::kNotOperational ? Result::kError : Result::kOk;
}

Result MasterHal::write(const ActuatorCommand& command) noexcept {
  if (owner_.load(std::memory_order_acquire) != kLoop) {  // the worker sets up a drive: nothing sent here
    sent_targets_.setConstant(std::numeric_limits<double>::quiet_NaN());
    return Result::kOk;
  }
  const auto now = clock_();
  std::array<bool, kLegs> following{};
  for (std::size_t i = 0; i < kLegs; ++i) following[i] = last_feedback_.state[i] == DriveState::kEnabled;
  std::size_t leg = 0;
  const LegAlarm violation = guard_.check(command.position, following, leg);
  canopen::CycleResult result;
  if (violation) {
    // Never on the bus: hold the last good command and stop all six where they are.
    if (!guard_alarm_) {
      guard_alarm_ = violation;
      guard_leg_ = leg;
    }
    master_->request_quick_stop();
    result = master_->cycle_write(guard_.last_good(), now);
  } else {
    result = master_->cycle_write(command.position, now);
  }
  for (std::size_t i = 0; i < kLegs; ++i) {
    sent_targets_[static_cast<Eigen::Index>(i)] = result == canopen::CycleResult::kNotOperational
                                                       ? std::numeric_limits<double>::quiet_NaN()
                                                       : master_->sent_target(i);
  }
  after_write(now);
  return result == canopen::CycleResult::kNotOperational ? Result::kError : Result::kOk;
}

std::string MasterHal::last_error() const {
  if (!setup_error_.empty()) return setup_error_;
  if (!worker_error_.empty() && owner_.load(std::memory_order_acquire) == kLoop) return worker_error_;
  return master_ ? master_->last_error() : std::string("master not constructed");
}

}  // namespace stewart::hal
