#include <cmath>

#include "ama/onboard/builtin_modules.hpp"
#include "module_util.hpp"

namespace ama::onboard {

bool GripperModule::performs(std::string_view action) const {
  const auto n = parse_indexed(action);
  return (n.base == "grab" || n.base == "release") && n.indices.size() <= 1;
}

StartResult GripperModule::start(std::string_view action, ModuleContext& context) {
  if (phase_ != Phase::idle)
    return StartResult::failed(std::string(action) + ": the gripper is busy with " + pending_action_);
  const auto n = parse_indexed(action);
  grab_ = n.base == "grab";
  payload_type_.clear();
  if (!n.indices.empty()) {
    const auto t = options_.types.find(n.indices[0]);
    if (t != options_.types.end()) payload_type_ = t->second;
  }
  pending_event_ = format_indexed(grab_ ? "grabbed" : "released", n.indices, n.dotted);
  pending_action_ = std::string(action);
  const auto& s = context.state();
  if (!options_.pick_height) {
    act(context);
    return StartResult::until({pending_event_});
  }
  if (s.landed) return StartResult::failed(pending_action_ + ": the vehicle is on the ground");
  pick_point_ = {s.position[0], s.position[1], s.home[2] + *options_.pick_height};
  if (options_.grid) {
    const auto cell = options_.grid->cell_at(s.position[0], s.position[1]);
    if (!cell) return StartResult::failed(pending_action_ + ": the vehicle is outside the grid");
    const auto c = options_.grid->centre(*cell);
    pick_point_[0] = c[0];
    pick_point_[1] = c[1];
  }
  cruise_z_ = s.position[2];
  deadline_ = context.time() + options_.timeout_s;
  command_ = context.send(vehicle::VehicleCommand::go_to(0, pick_point_[0], pick_point_[1], pick_point_[2]));
  phase_ = Phase::descending;
  return StartResult::until({pending_event_});
}

void GripperModule::act(ModuleContext& context) {
  command_ = context.send(grab_ ? vehicle::VehicleCommand::gripper_grab(0, payload_type_)
                                : vehicle::VehicleCommand::gripper_release(0, payload_type_));
  phase_ = Phase::acting;
}

void GripperModule::poll(ModuleContext& context, ModuleOutput& out) {
  const auto failed = [&](const char* what) {
    for (auto kind : {vehicle::NotificationKind::rejected, vehicle::NotificationKind::aborted})
      if (const auto* n = command_ ? context.find(*command_, kind) : nullptr) {
        out.faults.push_back(pending_action_ + ": " + what + " " + vehicle::to_string(kind) + ": " + n->reason);
        phase_ = Phase::idle;
        command_.reset();
        return true;
      }
    return false;
  };
  switch (phase_) {
    case Phase::idle:
      return;
    case Phase::descending: {
      if (failed("descent")) return;
      const auto& s = context.state();
      const double dxy = std::hypot(s.position[0] - pick_point_[0], s.position[1] - pick_point_[1]);
      const double dz = std::abs(s.position[2] - pick_point_[2]);
      const double speed = std::hypot(s.velocity[0], s.velocity[1], s.velocity[2]);
      if (dxy <= options_.tolerance && dz <= options_.tolerance && speed <= 0.3) {
        act(context);
      } else if (context.time() > deadline_) {
        out.faults.push_back(pending_action_ + ": the pick point was not reached within " +
                             std::to_string(static_cast<int>(options_.timeout_s)) + " s");
        phase_ = Phase::idle;
        command_.reset();
      }
      return;
    }
    case Phase::acting: {
      if (failed(grab_ ? "grab" : "release")) return;
      if (!command_ || !context.find(*command_, vehicle::NotificationKind::completed)) return;
      if (!options_.pick_height) {
        out.events.push_back(pending_event_);
        phase_ = Phase::idle;
        command_.reset();
        return;
      }
      command_ = context.send(vehicle::VehicleCommand::go_to(0, pick_point_[0], pick_point_[1], cruise_z_));
      phase_ = Phase::climbing;
      return;
    }
    case Phase::climbing: {
      if (failed("climb")) return;
      if (!command_ || !context.find(*command_, vehicle::NotificationKind::completed)) return;
      out.events.push_back(pending_event_);
      phase_ = Phase::idle;
      command_.reset();
      return;
    }
  }
}

}  // namespace ama::onboard
