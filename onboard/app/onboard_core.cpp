#include "onboard_core.hpp"

#include <algorithm>
#include <cstdio>
#include <utility>

#include "ama/common/controller_file.hpp"
#include "ama/common/json_input.hpp"
#include "ama/common/module_parameters.hpp"
#include "ama/onboard/builtin_modules.hpp"
#include "ama/onboard/red_detector.hpp"

namespace ama::onboard {

/// The vehicle link as the runtime sees it, plus the launch: arm and take off with command ids of
/// their own, whose notifications the runtime never sees.
class OnboardCore::LaunchLink final : public vehicle::VehicleLink {
 public:
  explicit LaunchLink(vehicle::VehicleLink& inner) : inner_(inner) {}
  [[nodiscard]] std::string vehicle_id() const override { return inner_.vehicle_id(); }
  void send(const vehicle::VehicleCommand& command) override { inner_.send(command); }
  void send_heartbeat() override { inner_.send_heartbeat(); }
  void advance(double dt) override { inner_.advance(dt); }
  [[nodiscard]] vehicle::VehicleState state() const override { return inner_.state(); }
  std::vector<vehicle::VehicleNotification> take_notifications() override {
    auto all = inner_.take_notifications();
    std::vector<vehicle::VehicleNotification> out;
    out.reserve(all.size());
    for (auto& n : all) {
      if (n.command_id == arm_id_ || n.command_id == takeoff_id_) {
        if (n.kind == vehicle::NotificationKind::rejected || n.kind == vehicle::NotificationKind::aborted)
          failure_ = "launch: " + std::string(vehicle::to_string(n.kind)) + " (" + n.reason + ")";
        else if (n.kind == vehicle::NotificationKind::completed && n.command_id == takeoff_id_)
          done_ = true;
        continue;
      }
      out.push_back(std::move(n));
    }
    return out;
  }
  std::optional<vehicle::CameraFrame> take_frame() override { return inner_.take_frame(); }

  void launch(double altitude_m) {
    done_ = false;
    failure_.clear();
    arm_id_ = next_id_++;
    takeoff_id_ = next_id_++;
    if (!inner_.state().armed) inner_.send(vehicle::VehicleCommand::arm(arm_id_));
    inner_.send(vehicle::VehicleCommand::takeoff(takeoff_id_, altitude_m));
  }
  [[nodiscard]] bool launched() const { return done_; }
  [[nodiscard]] const std::string& failure() const { return failure_; }

 private:
  vehicle::VehicleLink& inner_;
  vehicle::CommandId next_id_ = vehicle::CommandId{1} << 48;  // far from the runtime's ids
  vehicle::CommandId arm_id_ = 0;
  vehicle::CommandId takeoff_id_ = 0;
  bool done_ = false;
  std::string failure_;
};

ModuleRegistry onboard_module_registry() {
  ModuleRegistry r = builtin_module_registry();
  register_vision_modules(r);  // red_detector
  return r;
}

/// What the runtime flies when no vehicle is attached: on the ground, never moving; every
/// command is rejected.
class OnboardCore::NoVehicle final : public vehicle::VehicleLink {
 public:
  [[nodiscard]] std::string vehicle_id() const override { return "no vehicle"; }
  void send(const vehicle::VehicleCommand& command) override {
    notifications_.push_back({state_.time, vehicle::NotificationKind::rejected, command.id, "no vehicle attached"});
  }
  void send_heartbeat() override {}
  void advance(double dt) override { state_.time += dt; }
  [[nodiscard]] vehicle::VehicleState state() const override { return state_; }
  std::vector<vehicle::VehicleNotification> take_notifications() override { return std::exchange(notifications_, {}); }
  std::optional<vehicle::CameraFrame> take_frame() override { return std::nullopt; }

 private:
  vehicle::VehicleState state_;
  std::vector<vehicle::VehicleNotification> notifications_;
};

OnboardCore::OnboardCore(vehicle::VehicleLink& link, std::filesystem::path state_dir, CoreOptions options)
    : OnboardCore(nullptr, &link, std::move(state_dir), std::move(options)) {}

OnboardCore::OnboardCore(std::filesystem::path state_dir, CoreOptions options)
    : OnboardCore(std::make_unique<NoVehicle>(), nullptr, std::move(state_dir), std::move(options)) {}

OnboardCore::OnboardCore(std::unique_ptr<vehicle::VehicleLink> own, vehicle::VehicleLink* link,
                         std::filesystem::path state_dir, CoreOptions options)
    : state_dir_(std::move(state_dir)),
      options_(std::move(options)),
      attached_(link != nullptr),
      no_vehicle_(std::move(own)),
      link_(std::make_unique<LaunchLink>(link != nullptr ? *link : *no_vehicle_)),
      runtime_(std::make_unique<OnboardRuntime>(*link_, onboard_module_registry(), options_.runtime)),
      store_(state_dir_) {
  load_stored();
}

void OnboardCore::load_stored() {
  for (const auto& f : remove_interrupted_writes(state_dir_))
    load_notes_.push_back("removed " + f + " (a write interrupted before it completed; the file it was for is intact)");
  auto loaded = store_.load();
  if (!loaded)
    load_errors_.push_back("stored controller ignored: " + loaded.reason());
  else if (loaded.value())
    stored_ = std::move(*loaded.value());
  if (stored_) {
    auto updates = store_.load_updates(*stored_);
    updates_ = std::move(updates.chain);
    for (const auto& e : updates.errors) load_errors_.push_back("stored update " + e);
    if (!updates.removed.empty()) {
      std::string files;
      for (std::size_t i = 1; i < updates.removed.size(); ++i) files += (i > 1 ? ", " : " ") + updates.removed[i];
      load_notes_.push_back("removed the stored" + files + " (" + updates.removed[0] +
                            " a deploy of the stored controller was interrupted before it removed them)");
    }
  } else {
    std::error_code ec;
    if (const auto first = store_.update_file(1); std::filesystem::exists(first, ec))
      load_errors_.push_back("stored update " + first.filename().string() +
                             " ignored: no stored controller to apply it to");
  }
  auto modules = store_.load_modules();
  for (const auto& e : modules.errors) load_errors_.push_back("stored module " + e);
  for (auto& p : modules.modules) {
    if (auto s = runtime_->store_module(p); !s) {
      load_errors_.push_back("stored module " + p.id + " ignored: " + s.reason());
      continue;
    }
    const std::string id = p.id;
    modules_[id] = std::move(p);
  }
}

OnboardCore::~OnboardCore() = default;

vehicle::VehicleState OnboardCore::vehicle_state() const { return link_->state(); }

std::optional<std::string> OnboardCore::missing_module(const Controller& c) const {
  const BindingTable table(c);
  for (const auto& m : table.modules())
    if (!runtime_->loader().is_stored(m)) return m;
  return std::nullopt;
}

double OnboardCore::launch_altitude(const Controller& c) const {
  const BindingTable table(c);
  for (const auto& m : table.modules()) {
    const auto it = modules_.find(m);
    if (it == modules_.end() || it->second.kind != "grid_motion") continue;
    const auto& p = it->second.parameters;
    if (p.contains("altitude") && p["altitude"].is_number()) return p["altitude"].get<double>();
  }
  return options_.default_launch_altitude;
}

std::optional<std::string> OnboardCore::flying() const {
  const std::string vehicle = link_->vehicle_id();
  if (pending_launch_) return vehicle + " is launching " + pending_launch_->id().value;
  if (link_->state().landed) return std::nullopt;
  const RuntimeStatus r = runtime_->status();
  if (pending_replace_)
    return vehicle + " is handing over to " + pending_replace_->id().value + " (fallback, landing first)";
  if (r.deployed && !r.finished && !r.fallback)
    return vehicle + " is flying " + runtime_->enactor()->controller().id().value + " (state " +
           std::to_string(r.state) + ")";
  if (r.deployed && !r.finished)
    return vehicle + " is airborne under the fallback (" + to_string(r.fallback->reason) + ")";
  return vehicle + " is airborne";
}

std::optional<std::string> OnboardCore::launch_point_problem(const Controller& c) const {
  const BindingTable table(c);
  const auto at = link_->state().position;
  for (const auto& m : table.modules()) {
    const auto it = modules_.find(m);
    if (it == modules_.end() || it->second.kind != "grid_motion") continue;
    const auto& p = it->second.parameters;
    if (!p.contains("start_cell")) continue;
    const auto g = grid_geometry_from_json(p);
    if (!g || !p["start_cell"].is_number_unsigned()) continue;  // the module itself reports it when bound
    const auto start = p["start_cell"].get<std::uint64_t>();
    const auto cell = g.value().cell_at(at[0], at[1]);
    char where[96];
    std::snprintf(where, sizeof where, "launch point (%.1f, %.1f)", at[0], at[1]);
    const std::string wants = c.id().value + " starts in cell " + std::to_string(start) + " (module '" + m + "')";
    if (!cell) return std::string(where) + " is outside the grid of module '" + m + "'; " + wants;
    if (*cell != start) return std::string(where) + " is in cell " + std::to_string(*cell) + "; " + wants;
  }
  return std::nullopt;
}

namespace {
constexpr const char* kNoVehicle = "no vehicle attached (start ama-onboard with --sim or --vehicle-link dds)";
}  // namespace

Reply OnboardCore::deploy(Controller controller, bool replace) {
  if (!attached_) {
    // Kept for a later start with a vehicle (or START); the previous controller's updates go.
    if (auto s = store_.store(controller); !s) return Reply::refused("cannot store: " + s.reason());
    stored_ = std::move(controller);
    updates_.clear();
    if (auto cleared = store_.clear_updates(); !cleared)
      return Reply::ok("stored; stored updates of the previous controller not removed: " + cleared.reason());
    return Reply::ok("stored");
  }
  if (auto m = missing_module(controller))
    return Reply::refused("controller needs module '" + *m + "', which is not stored (publish it first)");
  const auto in_flight = flying();
  if (in_flight && !replace) return Reply::refused(*in_flight + "; use update, or deploy --replace");
  if (!in_flight)
    if (auto why = launch_point_problem(controller)) return Reply::refused(*why);
  if (auto s = store_.store(controller); !s) return Reply::refused("cannot store: " + s.reason());
  stored_ = controller;
  updates_.clear();
  const auto cleared = store_.clear_updates();
  Reply r;
  if (in_flight) {
    const std::string id = controller.id().value;
    pending_replace_ = std::move(controller);
    pending_resume_ = false;
    running_updates_.reset();
    const RuntimeStatus st = runtime_->status();
    if (pending_launch_) {
      pending_launch_.reset();
      resume_after_launch_ = false;
      link_->send(vehicle::VehicleCommand::land(0));
    } else if (st.deployed && !st.finished && !st.fallback) {
      runtime_->abort("replaced by " + id);
    } else if (!st.deployed || st.finished) {
      link_->send(vehicle::VehicleCommand::return_to_launch(0));
    }
    r = Reply::ok(*in_flight + "; handing over to the fallback (hold, return to launch, land), then " + id +
                  " starts from its initial state");
  } else {
    pending_replace_.reset();
    r = start_controller(std::move(controller), false);
  }
  if (!cleared) {
    const std::string e = "stored updates of the previous controller not removed: " + cleared.reason();
    if (r.accepted)
      r.detail += "; " + e;
    else
      r.reason += "; " + e;
    last_error_ = e;
  }
  return r;
}

Reply OnboardCore::start_controller(Controller controller, bool resume) {
  if (auto m = missing_module(controller))
    return Reply::refused("controller needs module '" + *m + "', which is not stored (publish it first)");
  if (link_->state().landed)
    if (auto why = launch_point_problem(controller)) return Reply::refused(*why);
  resume = resume && !updates_.empty();
  const bool takes_off = controller.alphabet().find("takeoff").has_value();
  const auto st = link_->state();
  if (st.landed && !takes_off) {
    const double alt = launch_altitude(controller);
    pending_launch_ = std::move(controller);
    resume_after_launch_ = resume;
    running_updates_.reset();
    link_->launch(alt);
    char buf[96];
    std::snprintf(buf, sizeof buf, "launching to %.1f m, then starting", alt);
    std::string detail = buf;
    if (resume) detail += " and resuming update " + updates_.back().update_id;
    return Reply::ok(detail);
  }
  pending_launch_.reset();
  resume_after_launch_ = false;
  resume_waiting_ = false;
  auto r = runtime_->deploy(std::move(controller));
  if (!r) return Reply::refused(r.reason());
  running_updates_ = 0;
  flew_ = false;
  last_error_.clear();
  std::string detail = "started";
  if (resume) detail += "; " + resume_updates();
  return Reply::ok(detail);
}

std::string OnboardCore::resume_updates() {
  std::string done;
  resume_waiting_ = false;
  for (std::size_t i = running_updates_.value_or(0); i < updates_.size(); ++i) {
    const std::string id = updates_[i].update_id;
    // An update of an update is flown once that one completed, as it was the first time.
    if (const auto st = runtime_->status(); i > 0 && st.update && !st.update->complete()) {
      resume_waiting_ = true;
      const std::string wait = "update " + id + " resumes once " + st.update->update_id + " completed";
      return done.empty() ? wait : done + "; " + wait;
    }
    const UpdateDecision d = runtime_->submit_update(updates_[i]);
    if (!d.accepted()) {
      last_error_ = "stored update " + id + " not resumed: " + to_string(d.status) + ": " + d.reason;
      return done.empty() ? last_error_ : done + "; " + last_error_;
    }
    running_updates_ = i + 1;
    char buf[200];
    std::snprintf(buf, sizeof buf, "resumed update %s: old state %u -> f = %u -> %u", id.c_str(), d.old_state,
                  d.mapped_state, d.new_state);
    done += done.empty() ? buf : std::string("; ") + buf;
  }
  return done;
}

Reply OnboardCore::update(ControllerUpdate update) {
  if (!attached_) return Reply::refused(kNoVehicle);
  if (pending_launch_) return Reply::refused("the vehicle is still launching; no controller runs yet");
  if (flew_ && link_->state().landed && runtime_->status().deployed)
    return Reply::refused(link_->vehicle_id() + " is back on the ground after flying " +
                          runtime_->enactor()->controller().id().value +
                          ": its mission is over and updates are taken in flight (deploy a new mission)");
  const std::string id = update.update_id;
  const ControllerUpdate package = update;
  const UpdateDecision d = runtime_->submit_update(std::move(update));
  if (!d.accepted()) return Reply::refused(std::string(to_string(d.status)) + ": " + d.reason);
  resume_waiting_ = false;  // the stored updates after the running one are replaced by this one
  Reply r = Reply::ok();
  r.swap_old_state = d.old_state;
  r.swap_new_state = d.new_state;
  char buf[200];
  std::snprintf(buf, sizeof buf, "hot-swapped %s: old state %u -> f = %u -> %u (%s)", id.c_str(), d.old_state,
                d.mapped_state, d.new_state,
                d.mode == StateMapMode::fire_begin_update ? "after beginUpdate" : "direct");
  r.detail = buf;
  // Stored after the updates the running controller already has; the swap stands either way.
  std::string not_stored;
  if (!running_updates_) {
    not_stored = "the controller it replaces is not stored";
  } else {
    const std::size_t index = *running_updates_ + 1;
    if (auto s = store_.store_update(package, index); !s) {
      not_stored = s.reason();
      running_updates_.reset();
    } else {
      updates_.resize(index - 1);
      updates_.push_back(package);
      running_updates_ = index;
    }
  }
  if (!not_stored.empty()) {
    last_error_ = "update " + id + " not stored (a restart would not resume it): " + not_stored;
    r.detail += "; " + last_error_;
  }
  return r;
}

Reply OnboardCore::store_module(const ama::ModuleContent& module) {
  ModulePackage p;
  p.id = module.module_id;
  p.kind = module.kind;
  std::string why = "not an object";
  p.parameters = json_input::parse_or_discarded(module.parameters_json, &why);
  if (p.parameters.is_discarded() || !p.parameters.is_object())
    return Reply::refused("module '" + p.id + "': parameters are not a JSON object (" + why + ")");
  p.payload = module.payload;
  // All checks first, then the file, then memory: a refused package leaves nothing behind.
  if (!onboard::valid_module_id(p.id))
    return Reply::refused("module id of " + std::to_string(p.id.size()) +
                          " bytes is not a plain name: use 1 to 64 of A-Z a-z 0-9 _ - . (not starting with '.')");
  try {
    const nlohmann::json kind = p.kind;
    check_module_parameters(p.kind, json_input::JsonAt(kind, "kind"), json_input::JsonAt(p.parameters, "parameters"));
  } catch (const json_input::InputError& e) {
    return Reply::refused("module '" + p.id + "' (" + p.kind + "): " + e.what());
  }
  if (auto s = runtime_->check_module(p); !s) return Reply::refused(s.reason());
  if (auto w = store_.store_module(p); !w) return Reply::refused("cannot store module: " + w.reason());
  if (auto s = runtime_->store_module(p); !s) return Reply::refused(s.reason());
  modules_[p.id] = std::move(p);
  return Reply::ok("stored");
}

Reply OnboardCore::command(OperatorCommand command, const std::string& argument) {
  if (!attached_) return Reply::refused(kNoVehicle);
  const auto st = runtime_->status();
  const std::string why = argument.empty() ? std::string("operator") : "operator: " + argument;
  switch (command) {
    case OperatorCommand::abort:
    case OperatorCommand::hold:
    case OperatorCommand::rtl:
    case OperatorCommand::land:
      if (pending_replace_) {
        const std::string id = pending_replace_->id().value;
        pending_replace_.reset();
        if (command == OperatorCommand::land) link_->send(vehicle::VehicleCommand::land(0));
        return Reply::ok("replacement by " + id + " cancelled" +
                         (command == OperatorCommand::land ? "; landing here" : "; the fallback flies on"));
      }
      if (pending_launch_) {
        pending_launch_.reset();
        resume_after_launch_ = false;
        link_->send(command == OperatorCommand::land || command == OperatorCommand::abort
                        ? vehicle::VehicleCommand::land(0)
                        : vehicle::VehicleCommand::return_to_launch(0));
        return Reply::ok("launch cancelled");
      }
      if (!st.deployed || st.finished) return Reply::refused("no controller is flying");
      runtime_->abort(why);
      running_updates_.reset();
      if (command == OperatorCommand::land) {
        link_->send(vehicle::VehicleCommand::land(0));
        return Reply::ok("fallback engaged; landing here");
      }
      return Reply::ok("fallback engaged: hold, then return to launch and land");
    case OperatorCommand::start: {
      if (st.deployed && !st.finished && !st.fallback) return Reply::refused("a controller is already running");
      if (!stored_) return Reply::refused("no stored controller to start");
      if (auto f = flying())
        return Reply::refused(*f + "; START starts the stored controller on the ground (land first)");
      pending_replace_.reset();
      return start_controller(*stored_, true);
    }
    case OperatorCommand::resume:
      return Reply::refused("resume is not supported: deploy a controller (or START the stored one)");
  }
  return Reply::refused("unknown command");
}

Reply OnboardCore::resume_stored() {
  if (!attached_) return Reply::refused(kNoVehicle);
  if (!stored_) return Reply::refused("no stored controller to resume");
  if (!link_->state().landed) {
    pending_replace_ = *stored_;
    pending_resume_ = true;
    link_->send(vehicle::VehicleCommand::return_to_launch(0));
    return Reply::ok("airborne: returning to launch; " + stored_->id().value + " resumes once landed");
  }
  return command(OperatorCommand::start);
}

void OnboardCore::step() {
  if (!attached_) return;
  if (pending_replace_ && link_->state().landed) {
    const RuntimeStatus st = runtime_->status();
    if (!st.deployed || st.finished) {
      const std::string id = pending_replace_->id().value;
      Reply r = start_controller(std::move(*pending_replace_), pending_resume_);
      pending_replace_.reset();
      pending_resume_ = false;
      last_error_ = r.accepted ? std::string() : "replacement " + id + " not started: " + r.reason;
    }
  }
  if (pending_launch_) {
    if (!link_->failure().empty()) {
      last_error_ = link_->failure();
      pending_launch_.reset();
    } else if (link_->launched()) {
      auto r = runtime_->deploy(std::move(*pending_launch_));
      pending_launch_.reset();
      if (!r) {
        last_error_ = "deploy after launch: " + r.reason();
      } else {
        running_updates_ = 0;
        flew_ = false;
        if (resume_after_launch_) (void)resume_updates();
      }
      resume_after_launch_ = false;
    }
  }
  runtime_->step();
  if (!flew_ && !link_->state().landed) {  // the runtime's status only until the first airborne tick
    const auto st = runtime_->status();
    flew_ = st.deployed && !st.finished;
  }
  if (resume_waiting_) {
    if (const auto st = runtime_->status(); !st.deployed || st.fallback || st.finished) {
      resume_waiting_ = false;
    } else if (st.update && st.update->complete()) {
      (void)resume_updates();
    }
  }
}

CoreStatus OnboardCore::status() const {
  const RuntimeStatus r = runtime_->status();
  CoreStatus s;
  s.time = r.time;
  if (pending_launch_) {
    s.mode = VehicleMode::launching;
  } else if (!r.deployed) {
    s.mode = VehicleMode::idle;
  } else if (r.finished) {
    s.mode = VehicleMode::done;
  } else if (r.fallback) {
    s.mode = VehicleMode::fallback;
  } else if (r.update && !r.update->complete()) {
    s.mode = VehicleMode::updating;
  } else {
    s.mode = VehicleMode::running;
  }
  if (r.deployed && !pending_launch_) {
    s.controller_id = runtime_->enactor()->controller().id().value;
    s.controller_hash = runtime_->enactor()->controller().hash();
    s.state = r.state;
  } else if (stored_) {
    s.controller_id = stored_->id().value;
    s.controller_hash = stored_->hash();
    s.state = stored_->lts().initial();
  }
  if (r.update) {
    s.update_id = r.update->update_id;
    s.update_phase = r.update->new_started    ? UpdatePhase::new_started
                     : r.update->reconfigured ? UpdatePhase::reconfigured
                     : r.update->old_stopped  ? UpdatePhase::old_stopped
                                              : UpdatePhase::hot_swapped;
  }
  s.bound_modules = r.bound_modules;
  s.last_error = !last_error_.empty() ? last_error_ : r.last_error;
  if (r.fallback && s.last_error.empty())
    s.last_error = std::string("fallback: ") + to_string(r.fallback->reason) + ": " + r.fallback->detail;
  return s;
}

}  // namespace ama::onboard
