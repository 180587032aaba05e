// The paper's Example 2 (reconfiguring delivery) flown in lockstep on the in-process simulator.
// Old mission: patrol cells 0 and 2 of a 3 x 2 grid of 10 m cells (0 1 2 / 3 4 5), flown by the
// module `motion`. New mission: p4 packages from D (cell 9) to cell 6, again and again, in a
// re-discretised workspace: cells 5 (shared), 6 7 8 9 towards D, and old cell 2 split into 10 and
// 11, flown by `motion_new` with the p4 gripper `gripper4`. Both join at the reconfigure, which may
// only happen in a shared cell (2 or 5); the old `motion` leaves then. The checks read the
// simulator: where the vehicle is, where each p4 box lies.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>

#include "ama/dcu/model_update.hpp"
#include "ama/lts/model.hpp"
#include "ama/onboard/builtin_modules.hpp"
#include "ama/sim/simulation.hpp"
#include "ama/station/modules_file.hpp"
#include "ama/synthesis/model_spec.hpp"
#include "onboard_core.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;
using onboard::CoreMode;
using onboard::LogKind;
using onboard::OnboardCore;

const std::string kModel = AMA_SOURCE_DIR "/tests/dcu/models/example2_reconfiguring_delivery.lts";
const std::string kModules = AMA_SOURCE_DIR "/tests/system/data/example2_modules.json";
const std::string kWorld = AMA_SOURCE_DIR "/sim/worlds/reconfiguring_delivery.json";

struct Mission {
  station::ModulesFile modules;
  Controller old_controller;
  ControllerUpdate update;
  onboard::GridGeometry old_grid;
  onboard::GridGeometry new_grid;
};

onboard::GridGeometry geometry_of(const station::ModulesFile& f, const std::string& id) {
  const auto* m = f.find(id);
  if (!m) throw std::runtime_error("no module " + id);
  auto g = onboard::grid_geometry_from_json(m->parameters);
  if (!g) throw std::runtime_error(g.reason());
  return g.value();
}

const Mission& mission() {
  static const Mission m = [] {
    Mission out;
    out.modules = station::read_modules_file(kModules).value();
    out.old_grid = geometry_of(out.modules, "motion");
    out.new_grid = geometry_of(out.modules, "motion_new");
    auto model = lts::compile_model_file(kModel);
    if (!model.ok()) throw std::runtime_error("model does not compile");
    auto old = synthesis::synthesise_in_model(model, "OldController");
    if (!old || !old.value().controller) throw std::runtime_error("OldController not synthesised");
    out.old_controller = station::with_bindings(*old.value().controller, out.modules);
    dcu::ModelUpdateOptions options;
    options.deployed = &out.old_controller;
    auto upd = dcu::synthesise_update_in_model(model, "Upd", options);
    if (!upd || !upd.value().outcome.update) throw std::runtime_error("Upd not synthesised");
    out.update = *upd.value().outcome.update;
    out.update.update_controller = station::with_update_bindings(out.update.update_controller, out.modules);
    out.update.modules_bind = out.modules.update_bind;
    out.update.modules_unbind = out.modules.update_unbind;
    return out;
  }();
  return m;
}

class Flight {
 public:
  explicit Flight(const std::string& name)
      : dir_(fs::temp_directory_path() / ("ama_ex2_" + std::to_string(::getpid()) + "_" + name)) {
    fs::remove_all(dir_);
    auto a = sim::load_airframe("large_quad");
    if (!a) throw std::runtime_error(a.reason());
    auto world = sim::load_world(kWorld);
    if (!world) throw std::runtime_error(world.reason());
    const sim::VehicleSpec spec = world.value().vehicles.at(0);
    world.value().vehicles.clear();
    simulation_ = std::make_unique<sim::Simulation>(world.value(), sim::SimulationOptions{240.0, 9, false});
    const auto v = simulation_->add_vehicle(spec, a.value());
    link_ = std::make_unique<sim::SimVehicleLink>(*simulation_, v);
    core_ = std::make_unique<OnboardCore>(*link_, dir_);
    for (const auto& m : mission().modules.modules) {
      const auto r = core_->store_module(station::module_content(m));
      if (!r.accepted) throw std::runtime_error(r.reason);
    }
  }
  ~Flight() { fs::remove_all(dir_); }

  void step() {
    core_->step();
    const auto& m = mission();
    const auto s = link_->state();
    const auto& log = core_->runtime().log();
    for (; scanned_ < log.size(); ++scanned_) {
      const auto& e = log[scanned_];
      if (e.kind == LogKind::phase && e.label == "started_new") started_new_ = true;
      if (e.kind == LogKind::reconfigured) {
        reconfigured_ = true;
        reconfigured_in_ = m.old_grid.cell_at(e.position[0], e.position[1]);
        bound_after_ = core_->status().bound_modules;
      }
      if (e.kind == LogKind::event && e.label.rfind("arrived[", 0) == 0 && reconfigured_)
        arrived_after_.insert(std::stoi(e.label.substr(8)));
      if (e.kind != LogKind::completed) continue;
      const auto cell = m.new_grid.cell_at(e.position[0], e.position[1]);
      if (e.label == "grabbed[4]" && cell != std::optional<std::uint32_t>(9)) fail("grab[4] away from D");
      if (e.label == "released[4]") {
        if (cell != std::optional<std::uint32_t>(6)) fail("release[4] away from cell 6");
        ++releases_;
      }
    }
    const auto old_cell = m.old_grid.cell_at(s.position[0], s.position[1]);
    if (!reconfigured_ && !old_cell) fail("outside the old workspace before the reconfigure at t=" + std::to_string(s.time));
    if (reconfigured_ && old_cell && *old_cell != 2 && *old_cell != 5)
      fail("in old-only cell " + std::to_string(*old_cell) + " after the reconfigure at t=" + std::to_string(s.time));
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
  bool start() {
    const auto r = core_->deploy(mission().old_controller);
    EXPECT_TRUE(r.accepted) << r.reason;
    return r.accepted && run_until([&] { return core_->status().mode == CoreMode::running; }, 60.0);
  }
  /// p4 boxes lying on the ground in cell `cell` of the new workspace.
  int boxes_in(std::uint32_t cell) const {
    int n = 0;
    for (const auto& o : simulation_->objects())
      n += o.type == "p4" && o.position.z() == 0.0 &&
           mission().new_grid.cell_at(o.position.x(), o.position.y()) == std::optional<std::uint32_t>(cell);
    return n;
  }

  OnboardCore& core() { return *core_; }
  const std::vector<std::string>& failures() const { return failures_; }
  bool reconfigured() const { return reconfigured_; }
  std::optional<std::uint32_t> reconfigured_in() const { return reconfigured_in_; }
  const std::vector<std::string>& bound_after() const { return bound_after_; }
  const std::set<int>& arrived_after() const { return arrived_after_; }
  int releases() const { return releases_; }
  std::size_t count(LogKind kind, const std::string& label = {}) const {
    std::size_t n = 0;
    for (const auto& e : core_->runtime().log())
      if (e.kind == kind && (label.empty() || e.label == label)) ++n;
    return n;
  }

 private:
  void fail(std::string what) {
    if (failures_.size() < 5) failures_.push_back(std::move(what));
  }

  fs::path dir_;
  std::unique_ptr<sim::Simulation> simulation_;
  std::unique_ptr<sim::SimVehicleLink> link_;
  std::unique_ptr<OnboardCore> core_;
  std::size_t scanned_ = 0;
  bool started_new_ = false;
  bool reconfigured_ = false;
  std::optional<std::uint32_t> reconfigured_in_;
  std::vector<std::string> bound_after_;
  std::set<int> arrived_after_;
  int releases_ = 0;
  std::vector<std::string> failures_;
};

std::string describe(const std::vector<std::string>& failures) {
  std::string s;
  for (const auto& f : failures) s += f + "; ";
  return s;
}

TEST(Example2Flight, OldPatrolFliesTheOldWorkspaceWithoutTheNewModules) {
  Flight f("old");
  ASSERT_TRUE(f.start());
  f.run_for(60.0);
  EXPECT_TRUE(f.failures().empty()) << describe(f.failures());
  EXPECT_GE(f.count(LogKind::event, "arrived[0]"), 2u);
  EXPECT_GE(f.count(LogKind::event, "arrived[2]"), 2u);
  EXPECT_EQ(f.core().status().bound_modules, std::vector<std::string>{"motion"});
}

std::vector<double> moments() {
  std::vector<double> v;
  for (int k = 0; k < 10; ++k) v.push_back(0.05 + 2.3 * k);
  return v;
}

class Example2HotSwap : public ::testing::TestWithParam<double> {};

TEST_P(Example2HotSwap, ReconfiguresInASharedCellThenDeliversP4WithTheNewModules) {
  const Mission& m = mission();
  Flight f("swap" + std::to_string(static_cast<int>(GetParam() * 100)));
  ASSERT_TRUE(f.start());
  f.run_for(GetParam());
  const auto r = f.core().update(m.update);
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(f.run_until([&] { return f.releases() >= 3; }, 900.0))
      << f.releases() << " p4 deliveries; " << describe(f.failures());
  EXPECT_TRUE(f.failures().empty()) << describe(f.failures());
  ASSERT_TRUE(f.reconfigured());
  ASSERT_TRUE(f.reconfigured_in().has_value());
  EXPECT_TRUE(*f.reconfigured_in() == 2 || *f.reconfigured_in() == 5) << "reconfigured in cell " << *f.reconfigured_in();
  EXPECT_EQ(f.bound_after(), (std::vector<std::string>{"gripper4", "motion_new"}));
  // D is reached through the new cells; every box dropped lies in cell 6.
  for (int c : {6, 7, 8, 9}) EXPECT_TRUE(f.arrived_after().count(c)) << "cell " << c;
  for (int c : {0, 1, 3, 4}) EXPECT_FALSE(f.arrived_after().count(c)) << "old-only cell " << c;
  EXPECT_EQ(f.boxes_in(6), f.releases());
  EXPECT_EQ(f.count(LogKind::reconfigured), 1u);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.count(LogKind::module_fault), 0u);
  const auto st = f.core().status();
  EXPECT_EQ(st.mode, CoreMode::running);
  ASSERT_TRUE(st.update_phase.has_value());
  EXPECT_EQ(*st.update_phase, onboard::UpdatePhase::started_new);
}

INSTANTIATE_TEST_SUITE_P(TenMoments, Example2HotSwap, ::testing::ValuesIn(moments()));

}  // namespace
}  // namespace ama::test
