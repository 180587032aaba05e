#pragma once
// Shared by the lockstep flight tests of the paper's scenarios: a mission (the old controller bound
// to its modules, updates synthesised against it and bound for the vehicle) and one vehicle on the
// in-process simulator with an onboard core, stepped in lockstep. A test derives from
// LockstepFlight and checks each step in on_step().
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "ama/dcu/model_update.hpp"
#include "ama/lts/model.hpp"
#include "ama/sim/simulation.hpp"
#include "ama/station/modules_file.hpp"
#include "ama/synthesis/model_spec.hpp"
#include "onboard_core.hpp"

namespace ama::test {

struct LockstepMission {
  station::ModulesFile modules;
  Controller old_controller;                        ///< bound to the modules
  std::map<std::string, ControllerUpdate> updates;  ///< by updatingController name, bound
};

/// Synthesises `old_name` of the model and each of `update_names` against it (the deployed
/// controller pinned), with the bindings and module lists of `modules_path`.
inline LockstepMission make_lockstep_mission(const std::string& model_path, const std::string& modules_path,
                                             const std::vector<std::string>& update_names,
                                             const std::string& old_name = "OldController") {
  LockstepMission out;
  out.modules = station::read_modules_file(modules_path).value();
  auto model = lts::compile_model_file(model_path);
  if (!model.ok()) throw std::runtime_error(model_path + " does not compile");
  auto old = synthesis::synthesise_in_model(model, old_name);
  if (!old || !old.value().controller)
    throw std::runtime_error(old_name + " not synthesised: " + (old ? old.value().reason() : old.reason()));
  // Checked by the independent verifier before anything flies.
  if (!old.value().verification || !old.value().verification->ok())
    throw std::runtime_error(old_name + ": the verifier does not confirm the controller");
  out.old_controller = station::with_bindings(*old.value().controller, out.modules);
  for (const auto& name : update_names) {
    dcu::ModelUpdateOptions options;
    options.deployed = &out.old_controller;
    auto upd = dcu::synthesise_update_in_model(model, name, options);
    if (!upd || !upd.value().outcome.update) throw std::runtime_error(name + " not synthesised");
    if (!upd.value().outcome.verification || !upd.value().outcome.verification->ok())
      throw std::runtime_error(name + ": the verifier does not confirm the update from every hot-swap point");
    ControllerUpdate u = *upd.value().outcome.update;
    u.update_controller = station::with_update_bindings(u.update_controller, out.modules);
    u.modules_bind = out.modules.update_bind;
    u.modules_unbind = out.modules.update_unbind;
    out.updates.emplace(name, std::move(u));
  }
  return out;
}

/// One vehicle flying a mission in lockstep; the modules of the mission are stored on board.
class LockstepFlight {
 public:
  LockstepFlight(const std::string& name, const LockstepMission& mission, sim::WorldSpec world,
                 const sim::VehicleSpec& vehicle, sim::Airframe airframe, sim::SimulationOptions options)
      : mission_(mission),
        dir_(std::filesystem::temp_directory_path() / ("ama_" + name + "_" + std::to_string(::getpid()))),
        world_(std::move(world)),
        vehicle_spec_(vehicle),
        airframe_(std::move(airframe)),
        options_(options) {
    std::filesystem::remove_all(dir_);
    world_.vehicles.clear();  // the vehicle is added here, with the airframe given
    boot();
    for (const auto& m : mission.modules.modules) {
      const auto r = core_->store_module(station::module_content(m));
      if (!r.accepted) throw std::runtime_error(r.reason);
    }
  }
  LockstepFlight(const LockstepFlight&) = delete;
  LockstepFlight& operator=(const LockstepFlight&) = delete;
  virtual ~LockstepFlight() {
    core_.reset();
    std::filesystem::remove_all(dir_);
  }

  /// A restart of the onboard process: the core is destroyed and a new one built on the same state
  /// directory (what it stored survives) over a fresh simulation (the vehicle on the ground at its
  /// launch point); then on_restart().
  void restart() {
    core_.reset();
    link_.reset();
    simulation_.reset();
    scanned = 0;
    boot();
    on_restart();
  }

  /// One tick of the core, then the test's checks.
  void step() {
    core_->step();
    on_step();
  }
  template <class F>
  bool run_until(F&& done, double timeout_s) {
    const double until = core_->status().time + timeout_s;
    while (core_->status().time < until) {
      step();
      if (done()) return true;
    }
    return false;
  }
  void run_for(double seconds) {
    const double until = core_->status().time + seconds;
    while (core_->status().time < until) step();
  }
  /// Deploys the mission's old controller and waits (up to a minute) until it runs.
  bool start() { return start(mission_.old_controller); }
  /// Deploys `c` and waits (up to a minute) until it runs.
  bool start(const Controller& c) {
    const auto r = core_->deploy(c);
    EXPECT_TRUE(r.accepted) << r.reason;
    return r.accepted && run_until([&] { return core_->status().mode == ama::VehicleMode::running; }, 60.0);
  }
  /// Log entries of `kind` (with `label`, when given).
  [[nodiscard]] std::size_t count(onboard::LogKind kind, const std::string& label = {}) const {
    std::size_t n = 0;
    for (const auto& e : core_->runtime().log())
      if (e.kind == kind && (label.empty() || e.label == label)) ++n;
    return n;
  }

  onboard::OnboardCore& core() { return *core_; }
  [[nodiscard]] vehicle::VehicleState state() const { return link_->state(); }
  [[nodiscard]] const sim::Simulation& simulation() const { return *simulation_; }
  [[nodiscard]] std::size_t vehicle() const { return vehicle_; }
  /// The onboard state directory.
  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
  [[nodiscard]] const std::vector<std::string>& failures() const { return failures_; }
  /// The failures, one line.
  [[nodiscard]] std::string describe() const {
    std::string s;
    for (const auto& f : failures_) s += f + "; ";
    return s;
  }

 protected:
  /// Called after every tick: reads the new log entries (from `scanned`) and the simulator.
  virtual void on_step() {}
  /// Called after restart(): the test forgets what it read of the previous run.
  virtual void on_restart() {}
  /// Records a failed check (the first five are kept).
  void fail(std::string what) {
    if (failures_.size() < 5) failures_.push_back(std::move(what));
  }
  [[nodiscard]] const std::vector<onboard::LogEntry>& log() const { return core_->runtime().log(); }
  std::size_t scanned = 0;  ///< log entries on_step() has read

 private:
  void boot() {
    simulation_ = std::make_unique<sim::Simulation>(world_, options_);
    vehicle_ = simulation_->add_vehicle(vehicle_spec_, airframe_);
    link_ = std::make_unique<sim::SimVehicleLink>(*simulation_, vehicle_);
    core_ = std::make_unique<onboard::OnboardCore>(*link_, dir_);
  }

  const LockstepMission& mission_;
  std::filesystem::path dir_;
  sim::WorldSpec world_;
  sim::VehicleSpec vehicle_spec_;
  sim::Airframe airframe_;
  sim::SimulationOptions options_;
  std::unique_ptr<sim::Simulation> simulation_;
  std::size_t vehicle_ = 0;
  std::unique_ptr<sim::SimVehicleLink> link_;
  std::unique_ptr<onboard::OnboardCore> core_;
  std::vector<std::string> failures_;
};

/// The large_quad airframe, or an exception.
inline sim::Airframe large_quad() {
  auto a = sim::load_airframe("large_quad");
  if (!a) throw std::runtime_error(a.reason());
  return a.value();
}

/// A large_quad on the ground at the origin of an empty world (no cameras), and its link.
struct GroundedVehicle {
  std::unique_ptr<sim::Simulation> simulation =
      std::make_unique<sim::Simulation>(sim::WorldSpec{}, sim::SimulationOptions{240.0, 7, false});
  std::unique_ptr<sim::SimVehicleLink> link =
      std::make_unique<sim::SimVehicleLink>(*simulation, simulation->add_vehicle(sim::VehicleSpec{}, large_quad()));
};

}  // namespace ama::test
