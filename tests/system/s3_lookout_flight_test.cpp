// Scenario S3 (fire lookout -> cover) flown in lockstep on the in-process simulator. Old mission:
// look out between A (cell 0) and B (cell 1) of a 3 x 2 grid, a 360-degree spin at each. The
// update, hot-swapped at many moments: no sensing or moving between stopOldSpec and startNewSpec
// (Theta_1), the reconfigure only after startNewSpec (Theta_2; it binds a gimbal module that points
// the camera down), startNewSpec only after the iterator was reset (Theta_3); then region C (cells
// 3, 4, 5) covered with the iterator and a return to launch.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <numbers>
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

const std::string kModel = AMA_SOURCE_DIR "/tests/system/models/s3_lookout_to_cover.lts";
const std::string kModules = AMA_SOURCE_DIR "/tests/system/data/s3_modules.json";
const std::set<std::uint32_t> kCover{3, 4, 5};

struct Mission {
  station::ModulesFile modules;
  Controller old_controller;
  ControllerUpdate update;
  onboard::GridGeometry grid;
};

const Mission& mission() {
  static const Mission m = [] {
    Mission out;
    out.modules = station::read_modules_file(kModules).value();
    out.grid = onboard::grid_geometry_from_json(out.modules.find("motion")->parameters).value();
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

class Lookout {
 public:
  explicit Lookout(const std::string& name)
      : dir_(fs::temp_directory_path() / ("ama_s3_" + std::to_string(::getpid()) + "_" + name)) {
    fs::remove_all(dir_);
    auto a = sim::load_airframe("large_quad");
    if (!a) throw std::runtime_error(a.reason());
    simulation_ = std::make_unique<sim::Simulation>(sim::WorldSpec{}, sim::SimulationOptions{240.0, 13, false});
    sim::VehicleSpec spec;
    spec.home = Eigen::Vector3d(-2.0, -2.0, 0.0);  // in cell 0 (A), the initial cell
    const auto v = simulation_->add_vehicle(spec, a.value());
    link_ = std::make_unique<sim::SimVehicleLink>(*simulation_, v);
    core_ = std::make_unique<OnboardCore>(*link_, dir_);
    for (const auto& m : mission().modules.modules) {
      const auto r = core_->store_module(station::module_content(m));
      if (!r.accepted) throw std::runtime_error(r.reason);
    }
  }
  ~Lookout() { fs::remove_all(dir_); }

  void step() {
    core_->step();
    const auto& log = core_->runtime().log();
    for (; scanned_ < log.size(); ++scanned_) {
      const auto& e = log[scanned_];
      if (e.kind == LogKind::phase) phases_.push_back(e.label);
      if (e.kind == LogKind::phase && e.label == "stopped_old") stopped_old_ = true;
      if (e.kind == LogKind::phase && e.label == "started_new") started_new_ = true;
      if (e.kind == LogKind::action && e.label == "reset_iterator" && !started_new_) reset_before_new_ = true;
      const auto cell = mission().grid.cell_at(e.position[0], e.position[1]);
      if (e.kind == LogKind::event && e.label == "arrived.next") {
        if (!started_new_) fail("a location of C reached before startNewSpec");
        if (!cell || !kCover.count(*cell)) fail("arrived.next outside C");
        if (cell) covered_.insert(*cell);
      }
      if (e.kind == LogKind::action && e.label == "return_to_launch" && covered_ != kCover)
        fail("return to launch before C was covered");
      if (e.kind == LogKind::action && stopped_old_ != started_new_ &&
          (e.label.rfind("go", 0) == 0 || e.label == "spin" || e.label == "has_next" || e.label == "remove_next"))
        fail(e.label + " between stopOldSpec and startNewSpec");
    }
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

  OnboardCore& core() { return *core_; }
  vehicle::VehicleState state() const { return link_->state(); }
  const std::vector<std::string>& failures() const { return failures_; }
  const std::vector<std::string>& phases() const { return phases_; }
  const std::set<std::uint32_t>& covered() const { return covered_; }
  bool reset_before_new() const { return reset_before_new_; }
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
  bool stopped_old_ = false;
  bool started_new_ = false;
  bool reset_before_new_ = false;
  std::vector<std::string> phases_;
  std::set<std::uint32_t> covered_;
  std::vector<std::string> failures_;
};

std::string describe(const std::vector<std::string>& failures) {
  std::string s;
  for (const auto& f : failures) s += f + "; ";
  return s;
}

TEST(S3Lookout, OldLookoutSpinsAtAAndB) {
  Lookout f("old");
  ASSERT_TRUE(f.start());
  f.run_for(90.0);
  EXPECT_TRUE(f.failures().empty()) << describe(f.failures());
  EXPECT_GE(f.count(LogKind::event, "arrived[0]"), 2u);
  EXPECT_GE(f.count(LogKind::event, "arrived[1]"), 2u);
  EXPECT_GE(f.count(LogKind::event, "spin_done"), 4u);
  EXPECT_EQ(f.count(LogKind::action, "go.next"), 0u);
}

std::vector<double> moments() {
  std::vector<double> v;
  for (int k = 0; k < 10; ++k) v.push_back(0.05 + 2.9 * k);
  return v;
}

class S3HotSwap : public ::testing::TestWithParam<double> {};

TEST_P(S3HotSwap, ThetasHoldThenRegionCCoveredAndBackHome) {
  const Mission& m = mission();
  Lookout f("swap" + std::to_string(static_cast<int>(GetParam() * 100)));
  ASSERT_TRUE(f.start());
  f.run_for(GetParam());
  const auto r = f.core().update(m.update);
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(f.run_until([&] { return f.state().landed && !f.state().armed; }, 900.0)) << describe(f.failures());
  f.run_for(1.0);
  EXPECT_TRUE(f.failures().empty()) << describe(f.failures());
  // Theta_2 and Theta_3: startNew after the iterator reset, the reconfigure after startNew.
  ASSERT_EQ(f.phases().size(), 3u);
  EXPECT_EQ(f.phases().back(), "reconfigured");
  EXPECT_EQ(std::set<std::string>(f.phases().begin(), f.phases().end()),
            (std::set<std::string>{"stopped_old", "started_new", "reconfigured"}));
  EXPECT_TRUE(f.reset_before_new());
  EXPECT_EQ(f.covered(), kCover);
  EXPECT_NEAR(f.state().gimbal_pitch, -std::numbers::pi / 2, 0.02);  // pointed down at the reconfigure
  const auto s = f.state();
  EXPECT_LT(std::hypot(s.position[0] - s.home[0], s.position[1] - s.home[1]), 2.0);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.count(LogKind::module_fault), 0u);
}

INSTANTIATE_TEST_SUITE_P(TenMoments, S3HotSwap, ::testing::ValuesIn(moments()));

}  // namespace
}  // namespace ama::test
