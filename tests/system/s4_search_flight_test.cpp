// Scenario S4 (patrol -> search and rescue) flown in lockstep on the in-process simulator with its
// camera and the OpenCV red-object detector. Old mission: patrol the six cells of a
// 3 x 2 grid of 10 m cells at 20 m. The update, hot-swapped at many moments: between stopOldSpec
// and startNewSpec only the height changes (down to 4 m); the reconfigure binds the low-height
// motion module, the gimbal (which points the camera down) and the detector (which looks only at
// frames taken pointing down); the high-height motion module leaves; then every cell's image is
// processed before moving on, and on finding the red object (lying in cell 4) the vehicle lands.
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

/// The 3 x 2 instance (red object in cell 4) and the paper's 8 x 6 = 48 cells (red object in 27).
struct Setup {
  std::string model;
  std::string modules;
  std::uint32_t red_cell = 0;
  std::uint32_t cells = 0;
};
const Setup kSmall{AMA_SOURCE_DIR "/tests/system/models/s4_search_and_rescue.lts",
                   AMA_SOURCE_DIR "/tests/system/data/s4_modules.json", 4, 6};
const Setup kPaper{AMA_SOURCE_DIR "/tests/system/models/s4_search_and_rescue_48.lts",
                   AMA_SOURCE_DIR "/tests/system/data/s4_48_modules.json", 27, 48};

struct Mission {
  Setup setup;
  station::ModulesFile modules;
  Controller old_controller;
  ControllerUpdate update;
  onboard::GridGeometry grid;
};

Mission make_mission(const Setup& setup) {
  {
    Mission out;
    out.setup = setup;
    const std::string kModel = setup.model;
    out.modules = station::read_modules_file(setup.modules).value();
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
  }
}

const Mission& mission(const Setup& setup) {
  static const Mission small = make_mission(kSmall);
  static const Mission paper = make_mission(kPaper);
  return setup.cells == kSmall.cells ? small : paper;
}

class Search {
 public:
  Search(const std::string& name, const Setup& setup = kSmall)
      : m_(mission(setup)), dir_(fs::temp_directory_path() / ("ama_s4_" + std::to_string(::getpid()) + "_" + name)) {
    fs::remove_all(dir_);
    auto a = sim::load_airframe("large_quad");
    if (!a) throw std::runtime_error(a.reason());
    sim::Airframe af = a.value();
    af.camera.enabled = true;  // looking forward until the update's gimbal module points it down
    sim::WorldSpec w;
    sim::WorldObject red;
    red.id = "casualty";
    red.kind = sim::ObjectKind::red_object;
    const auto c = m_.grid.centre(m_.setup.red_cell);
    red.position = Eigen::Vector3d(c[0], c[1], 0.0);
    red.radius = 1.5;
    w.objects.push_back(red);
    simulation_ = std::make_unique<sim::Simulation>(w, sim::SimulationOptions{240.0, 11, true});
    sim::VehicleSpec spec;
    spec.home = Eigen::Vector3d(-2.0, -2.0, 0.0);  // in cell 0, the initial cell
    const auto v = simulation_->add_vehicle(spec, af);
    link_ = std::make_unique<sim::SimVehicleLink>(*simulation_, v);
    core_ = std::make_unique<OnboardCore>(*link_, dir_);
    for (const auto& m : m_.modules.modules) {
      const auto r = core_->store_module(station::module_content(m));
      if (!r.accepted) throw std::runtime_error(r.reason);
    }
  }
  ~Search() { fs::remove_all(dir_); }

  void step() {
    core_->step();
    const auto s = link_->state();
    const auto& log = core_->runtime().log();
    for (; scanned_ < log.size(); ++scanned_) {
      const auto& e = log[scanned_];
      if (e.kind == LogKind::phase && e.label == "stopped_old") stopped_old_ = true;
      if (e.kind == LogKind::phase && e.label == "started_new") started_new_ = true;
      if (e.kind == LogKind::reconfigured) bound_after_ = core_->status().bound_modules;
      if (e.kind == LogKind::event && e.label.rfind("arrived[", 0) == 0) processed_here_ = false;
      if (e.kind == LogKind::event && (e.label == "red_found" || e.label == "red_not_found")) {
        processed_here_ = true;
        const auto cell = m_.grid.cell_at(e.position[0], e.position[1]);
        if (e.label == "red_found") found_in_.push_back(cell ? static_cast<int>(*cell) : -1);
        if (e.label == "red_not_found" && cell == std::optional<std::uint32_t>(m_.setup.red_cell))
          fail("the red object was not seen from above it");
      }
      if (e.kind != LogKind::action) continue;
      const bool go = e.label.rfind("go[", 0) == 0;
      if (stopped_old_ != started_new_ && e.label.rfind("height[", 0) != 0 && e.label != "stopOldSpec" &&
          e.label != "startNewSpec")
        fail(e.label + " between stopOldSpec and startNewSpec");
      if (!stopped_old_ && go && e.position[2] < 15.0) fail("old patrol move below the high height");
      if (started_new_ && go) {
        ++new_moves_;
        if (!processed_here_) fail(e.label + " before the image of this cell was processed");
        if (e.position[2] > 6.0) fail(e.label + " not at the low height");
      }
      if (started_new_ && e.label == "process_image" && e.position[2] > 6.0) {
        fail("image processed above the low height");
      }
    }
    if (!stopped_old_ && s.time > 15.0 && s.position[2] < 14.0 && !s.landed) fail("old patrol below 14 m");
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
    const auto r = core_->deploy(m_.old_controller);
    EXPECT_TRUE(r.accepted) << r.reason;
    return r.accepted && run_until([&] { return core_->status().mode == CoreMode::running; }, 60.0);
  }

  OnboardCore& core() { return *core_; }
  const vehicle::VehicleState state() const { return link_->state(); }
  const std::vector<std::string>& failures() const { return failures_; }
  const std::vector<std::string>& bound_after() const { return bound_after_; }
  const std::vector<int>& found_in() const { return found_in_; }
  int new_moves() const { return new_moves_; }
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

  const Mission& m_;
  fs::path dir_;
  std::unique_ptr<sim::Simulation> simulation_;
  std::unique_ptr<sim::SimVehicleLink> link_;
  std::unique_ptr<OnboardCore> core_;
  std::size_t scanned_ = 0;
  bool stopped_old_ = false;
  bool started_new_ = false;
  bool processed_here_ = false;
  int new_moves_ = 0;
  std::vector<std::string> bound_after_;
  std::vector<int> found_in_;
  std::vector<std::string> failures_;
};

std::string describe(const std::vector<std::string>& failures) {
  std::string s;
  for (const auto& f : failures) s += f + "; ";
  return s;
}

TEST(S4Search, OldPatrolStaysHighAndVisitsEveryCell) {
  Search f("old");
  ASSERT_TRUE(f.start());
  f.run_for(120.0);
  EXPECT_TRUE(f.failures().empty()) << describe(f.failures());
  for (int c = 0; c < 6; ++c) EXPECT_GE(f.count(LogKind::event, "arrived[" + std::to_string(c) + "]"), 1u) << c;
  EXPECT_EQ(f.count(LogKind::action, "process_image"), 0u);
  EXPECT_EQ(f.core().status().bound_modules, (std::vector<std::string>{"flight", "motion"}));
}

/// Flies the old patrol for `moment` seconds, hot-swaps the update and checks the search.
void swap_and_search(const Setup& setup, double moment) {
  const Mission& m = mission(setup);
  Search f("swap" + std::to_string(setup.cells) + "_" + std::to_string(static_cast<int>(moment * 100)), setup);
  ASSERT_TRUE(f.start());
  f.run_for(moment);
  const auto r = f.core().update(m.update);
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(f.run_until([&] { return f.state().landed && !f.state().armed; }, 1800.0)) << describe(f.failures());
  f.run_for(1.0);  // the landing reported
  EXPECT_TRUE(f.failures().empty()) << describe(f.failures());
  EXPECT_EQ(f.bound_after(), (std::vector<std::string>{"camera", "flight", "motion_low", "red"}));
  EXPECT_EQ(f.found_in(), std::vector<int>{static_cast<int>(setup.red_cell)});
  EXPECT_EQ(f.count(LogKind::event, "landed"), 1u);
  const auto c = m.grid.centre(setup.red_cell);
  const auto s = f.state();
  EXPECT_LT(std::hypot(s.position[0] - c[0], s.position[1] - c[1]), 3.0) << "landed away from the red object";
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.count(LogKind::module_fault), 0u);
  EXPECT_EQ(f.count(LogKind::phase, "reconfigured"), 1u);
}

std::vector<double> moments() {
  std::vector<double> v;
  for (int k = 0; k < 10; ++k) v.push_back(0.05 + 3.1 * k);
  return v;
}

class S4HotSwap : public ::testing::TestWithParam<double> {};

TEST_P(S4HotSwap, OnlyHeightChangesInTheTransitionThenEveryCellLookedAtAndLandsOnTheRedObject) {
  swap_and_search(kSmall, GetParam());
}

INSTANTIATE_TEST_SUITE_P(TenMoments, S4HotSwap, ::testing::ValuesIn(moments()));

// The paper's size: 48 cells, the red object in cell 27, swaps at three moments.
class S4PaperSize : public ::testing::TestWithParam<double> {};

TEST_P(S4PaperSize, FortyEightCellsSearchedUntilTheRedObjectIsFound) { swap_and_search(kPaper, GetParam()); }

INSTANTIATE_TEST_SUITE_P(ThreeMoments, S4PaperSize, ::testing::Values(0.05, 23.5, 61.0));

}  // namespace
}  // namespace ama::test
