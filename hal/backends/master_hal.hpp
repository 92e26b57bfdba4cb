#pragma once
// The ActuatorHal of both backends: the CiA 402 master (hal/canopen) in front of six drives on a CAN
// bus. The backends differ only in what is behind the bus: real drives on SocketCAN (CanopenHal) or the
// simulated drives (VirtualHal). The cycle calls forward to Master::cycle_read / cycle_write with the
// steady clock; lifecycle calls catch CanopenError and keep its reason for last_error().

#include <chrono>
#include <memory>
#include <string>

#include "hal/actuator_hal.hpp"
#include "hal/canopen/master.hpp"

namespace stewart::hal {

class MasterHal : public ActuatorHal {
 public:
  ~MasterHal() override = default;

  Result configure() override;
  Result activate() override;
  Result deactivate() override;

  void request_enable(const LegVector& hold) noexcept override;
  void request_disable() noexcept override { master_->request_disable(); }
  void request_quick_stop() noexcept override { master_->request_quick_stop(); }
  void request_fault_reset() noexcept override { master_->request_fault_reset(); }

  Result read(ActuatorFeedback& feedback) noexcept override;
  Result write(const ActuatorCommand& command) noexcept override;

  std::string last_error() const override;
  const char* backend_name() const noexcept override { return name_.c_str(); }

  /// The master (set-up thread or loop thread only, like the master itself).
  const canopen::Master& master() const noexcept { return *master_; }

 protected:
  explicit MasterHal(std::string name) : name_(std::move(name)) {}
  /// Set-up, called by the backend's constructor once its bus exists. Throws CanopenError (bus load).
  void init_master(can::CanBus& bus, const canopen::CanopenConfig& config, canopen::MasterHooks hooks = {});
  /// Runs after every cycle_write on the loop thread (the in-process simulation steps its drives here).
  virtual void after_write(std::chrono::steady_clock::time_point now) noexcept { (void)now; }

  std::unique_ptr<canopen::Master> master_;
  std::string name_;
  std::string setup_error_;  // lifecycle failures (set-up thread)
  bool active_ = false;
};

}  // namespace stewart::hal
