#include "hal/actuator_hal.hpp"

namespace stewart::hal {

const char* to_string(DriveState state) noexcept {
  switch (state) {
    case DriveState::kOffline: return "offline";
    case DriveState::kDisabled: return "disabled";
    case DriveState::kEnabling: return "enabling";
    case DriveState::kEnabled: return "enabled";
    case DriveState::kQuickStop: return "quick_stop";
    case DriveState::kFault: return "fault";
  }
  return "unknown";
}

}  // namespace stewart::hal
