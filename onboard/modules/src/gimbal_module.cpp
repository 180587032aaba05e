#include <numbers>

#include "ama/onboard/builtin_modules.hpp"
#include "module_util.hpp"

namespace ama::onboard {

bool GimbalModule::performs(std::string_view action) const {
  const auto n = parse_indexed(action);
  return (n.indices.empty() && (n.base == "camera_down" || n.base == "camera_forward")) ||
         (n.base == "tilt" && n.indices.size() == 1);
}

StartResult GimbalModule::start(std::string_view action, ModuleContext& context) {
  const auto n = parse_indexed(action);
  double deg = 0.0;
  if (n.base == "camera_down") {
    deg = -90.0;
    pending_event_ = "camera_is_down";
  } else if (n.base == "camera_forward") {
    deg = 0.0;
    pending_event_ = "camera_is_forward";
  } else {
    const auto k = detail::parse_index(n.indices[0]);
    if (!k || *k >= angles_deg_.size()) return StartResult::failed(std::string(action) + ": no such angle");
    deg = angles_deg_[*k];
    pending_event_ = format_indexed("tilted", n.indices, n.dotted);
  }
  command_ = context.send(vehicle::VehicleCommand::set_gimbal_pitch(0, deg * std::numbers::pi / 180.0));
  return StartResult::until({pending_event_});
}

void GimbalModule::on_bind(ModuleContext& context) {
  if (on_bind_deg_)
    context.send(vehicle::VehicleCommand::set_gimbal_pitch(0, *on_bind_deg_ * std::numbers::pi / 180.0));
}

void GimbalModule::poll(ModuleContext& context, ModuleOutput& out) {
  if (detail::settle(context, command_, pending_event_, "gimbal", out)) command_.reset();
}

}  // namespace ama::onboard
