#include "hal/backends/master_hal.hpp"

namespace stewart::hal {

void MasterHal::init_master(can::CanBus& bus, const canopen::CanopenConfig& config, canopen::MasterHooks hooks) {
  master_ = std::make_unique<canopen::Master>(bus, config, std::move(hooks));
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
    return Result::kOk;
  } catch (const std::exception& e) {
    setup_error_ = std::string("activate: ") + e.what();
    return Result::kError;
  }
}

Result MasterHal::deactivate() {
  if (!active_) return Result::kOk;
  master_->deactivate();
  active_ = false;
  return Result::kOk;
}

void MasterHal::request_enable(const LegVector& hold) noexcept {
  // The master commands each drive's actual position until it is enabled, so `hold` is implied.
  (void)hold;
  master_->request_enable();
}

Result MasterHal::read(ActuatorFeedback& feedback) noexcept {
  const auto result = master_->cycle_read(std::chrono::steady_clock::now());
  master_->fill_feedback(feedback);
  return result == canopen::CycleResult::kNotOperational ? Result::kError : Result::kOk;
}

Result MasterHal::write(const ActuatorCommand& command) noexcept {
  const auto now = std::chrono::steady_clock::now();
  const auto result = master_->cycle_write(command.position, now);
  after_write(now);
  return result == canopen::CycleResult::kNotOperational ? Result::kError : Result::kOk;
}

std::string MasterHal::last_error() const {
  if (!setup_error_.empty()) return setup_error_;
  return master_ ? master_->last_error() : std::string("master not constructed");
}

}  // namespace stewart::hal
