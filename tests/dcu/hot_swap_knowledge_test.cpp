// The update the vehicle runs is C', f and its old controller: the vehicle maps only the old
// controller's state at the hot swap. Synthesis and verification must agree on that object, not
// on a controller that knows more of the old run than the vehicle does.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "ama/dcu/model_update.hpp"
#include "ama/lts/model.hpp"

namespace ama::dcu {
namespace {

namespace fs = std::filesystem;
const std::string kModels = AMA_SOURCE_DIR "/tests/dcu/models/";
const std::string kIndustry = AMA_SHARED_DIR "/corpus/mtsa/dcu/2017-TSE-Industry.lts";

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(HotSwapKnowledge, UpdateWaitsUntilItKnowsTheFluentTheOldControllerDoesNotTrack) {
  auto model = lts::compile_model_file(kModels + "untracked_fluent.lts");
  ASSERT_TRUE(model.ok());
  auto r = synthesise_update_in_model(model, "Upd");
  ASSERT_TRUE(r.ok()) << r.reason();
  const auto& o = r.value().outcome;
  ASSERT_TRUE(o.realizable) << o.reason();
  ASSERT_TRUE(o.verification.has_value());
  EXPECT_TRUE(ama::synthesis::verified(o.verification)) << ama::synthesis::describe(o.verification);
  EXPECT_TRUE(std::any_of(o.warnings.begin(), o.warnings.end(),
                          [](const std::string& w) { return has(w, "knows only its old controller's state"); }));
  // Checked again from the model, as `ama-ground verify` does.
  auto problem = update_problem_from_model(model, "Upd");
  ASSERT_TRUE(problem.ok()) << problem.reason();
  const auto report = verify_update(problem.value().problem, *o.update);
  EXPECT_TRUE(report.ok()) << report.message;
  // The deployed update satisfies the new safety over the whole run, old part included.
  const auto check = lts::check_assert(model, "NEW_SAFE", "U");
  EXPECT_EQ(check.verdict, lts::AssertCheck::Verdict::holds) << check.message;
}

TEST(HotSwapKnowledge, StateMapToAFullInformationStateIsCaught) {
  // The same C' with f sending every old state to one state of C': most such maps enter C' where it
  // assumes F, or past the update's actions, and the verifier finds a run that shows it.
  auto model = lts::compile_model_file(kModels + "untracked_fluent.lts");
  ASSERT_TRUE(model.ok());
  auto r = synthesise_update_in_model(model, "Upd");
  ASSERT_TRUE(r.ok() && r.value().outcome.realizable);
  auto problem = update_problem_from_model(model, "Upd");
  ASSERT_TRUE(problem.ok());
  const auto& good = *r.value().outcome.update;
  const Controller& cn = good.update_controller;
  std::size_t caught = 0, tried = 0;
  for (StateId target = 0; target < cn.lts().num_states(); ++target) {
    std::vector<StateId> f(good.state_map.size(), target);
    ControllerUpdate mutant = good;
    mutant.state_map = StateMap(std::move(f));
    ++tried;
    const auto report = verify_update(problem.value().problem, mutant);
    if (!report.ok()) {
      ++caught;
      EXPECT_FALSE(report.trace.empty()) << report.message;
    }
  }
  EXPECT_GT(tried, 0u);
  EXPECT_GT(caught, 0u) << "no state map into C' was refused";
}

TEST(HotSwapKnowledge, IndustryCaseStudyNeedsTheWholeOldRun) {
  // TSE Industry: the new TOR policy reads NewTORDone, which adjustGF1 resets and the old
  // controller (for TORDone) does not track. From the old controller's state no update exists;
  // MTSA's C_u, which tracks NewTORDone from the start, does, and satisfies the case study's own
  // statement of correctness.
  auto model = lts::compile_model_file(kIndustry);
  ASSERT_TRUE(model.ok());
  auto r = synthesise_update_in_model(model, "UpdCont");
  ASSERT_TRUE(r.ok()) << r.reason();
  const auto& o = r.value().outcome;
  EXPECT_FALSE(o.realizable);
  EXPECT_FALSE(o.update.has_value());
  EXPECT_TRUE(o.history_dependent) << o.reason();
  EXPECT_TRUE(has(o.reason(), "NewTORDone")) << o.reason();
  ASSERT_TRUE(o.full_controller.has_value());
  for (const char* f : {"TEST_FORMULA1", "TEST_FORMULA2", "TEST_FORMULA3"}) {
    const auto check = lts::check_assert(model, f, "UPDATE_CONTROLLER");
    EXPECT_EQ(check.verdict, lts::AssertCheck::Verdict::holds) << f << ": " << check.message;
  }
}

/// C' with one transition left out, or sent to another state.
Controller mutate(const Controller& c, std::size_t which, bool redirect) {
  const Lts& lts = c.lts();
  LtsBuilder b(lts.num_states());
  b.set_initial(lts.initial());
  std::size_t k = 0;
  for (StateId s = 0; s < lts.num_states(); ++s)
    for (const auto& e : lts.out(s)) {
      if (k++ != which) {
        b.add_transition(s, e.label, e.target);
      } else if (redirect) {
        b.add_transition(s, e.label, static_cast<StateId>((e.target + 1) % lts.num_states()));
      }
    }
  return Controller::make(c.id().value, c.alphabet(), c.controllable_flags(), std::move(b).build()).value();
}

TEST(HotSwapKnowledge, MutatedUpdatesAreCaughtWithATrace) {
  const std::vector<std::pair<std::string, std::string>> cases{{kModels + "example3_surveillance.lts", "UpdBottom"},
                                                               {kModels + "example1_delivery.lts", "Upd"},
                                                               {kModels + "untracked_fluent.lts", "Upd"}};
  for (const auto& [file, name] : cases) {
    auto model = lts::compile_model_file(file);
    ASSERT_TRUE(model.ok()) << file;
    auto r = synthesise_update_in_model(model, name);
    ASSERT_TRUE(r.ok() && r.value().outcome.realizable) << file;
    auto problem = update_problem_from_model(model, name);
    ASSERT_TRUE(problem.ok());
    const auto& good = *r.value().outcome.update;
    const std::size_t n = good.update_controller.lts().num_transitions();
    std::size_t removed_caught = 0, redirected_caught = 0;
    for (std::size_t k = 0; k < n; ++k)
      for (const bool redirect : {false, true}) {
        ControllerUpdate mutant = good;
        mutant.update_controller = mutate(good.update_controller, k, redirect);
        const auto report = verify_update(problem.value().problem, mutant);
        if (report.ok()) continue;
        (redirect ? redirected_caught : removed_caught) += 1;
        EXPECT_FALSE(report.trace.empty() && report.cycle.empty()) << file << ": " << report.message;
        EXPECT_FALSE(report.message.empty());
      }
    // Leaving a transition out deadlocks, blocks an uncontrollable action or breaks a goal wherever
    // the closed loop takes it; sending it elsewhere is caught unless the two states behave alike.
    EXPECT_GT(removed_caught * 2, n) << file << ": " << removed_caught << " of " << n;
    EXPECT_GT(redirected_caught, 0u) << file;
  }
}

/// Every updating controller of the corpus and of our models: synthesis's own verification and the
/// verifier run on the update as written to a file (C', f, old controller) give the same answer.
TEST(HotSwapKnowledge, SynthesisAndVerificationAgreeOnEveryUpdate) {
  std::vector<fs::path> files;
  for (const auto* dir : {AMA_SHARED_DIR "/corpus/mtsa/dcu", AMA_SHARED_DIR "/corpus/mtsa/dcu/older",
                          AMA_SOURCE_DIR "/tests/dcu/models", AMA_SOURCE_DIR "/tests/system/models"})
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().extension() == ".lts") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::size_t realizable = 0, checked = 0;
  for (const auto& file : files) {
    auto model = lts::compile_model_file(file);
    ASSERT_TRUE(model.ok()) << file;
    for (const auto& u : model.updating_controllers()) {
      auto r = synthesise_update_in_model(model, u.name);
      if (!r.ok()) continue;  // a model the reduction cannot read (reported as an error, not an answer)
      ++checked;
      const auto& o = r.value().outcome;
      if (!o.realizable) {
        EXPECT_FALSE(o.update.has_value()) << file.filename() << " " << u.name;
        continue;
      }
      ++realizable;
      ASSERT_TRUE(o.verification.has_value()) << file.filename() << " " << u.name;
      EXPECT_TRUE(ama::synthesis::verified(o.verification))
          << file.filename() << " " << u.name << ": " << ama::synthesis::describe(o.verification);
      auto problem = update_problem_from_model(model, u.name);
      ASSERT_TRUE(problem.ok()) << problem.reason();
      const auto again = verify_update(problem.value().problem, *o.update);
      EXPECT_EQ(again.ok(), ama::synthesis::verified(o.verification))
          << file.filename() << " " << u.name << ": " << again.message;
    }
  }
  EXPECT_GE(checked, 20u);
  EXPECT_GE(realizable, 15u);
}

}  // namespace
}  // namespace ama::dcu
