// The TSE case studies of MTSA's DCU corpus: old, new and update controllers synthesise, the update
// is verified, and TEST_FORMULA1..3 hold on UPDATE_CONTROLLER where the model defines them (for
// Industry, only MTSA's C_u with the whole old run in view exists; see hot_swap_knowledge_test).
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include "ama/dcu/model_update.hpp"
#include "ama/synthesis/model_spec.hpp"

namespace ama::dcu {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> case_studies() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(AMA_SHARED_DIR "/corpus/mtsa/dcu"))
    if (e.is_regular_file() && e.path().extension() == ".lts") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

class TseCaseStudy : public ::testing::TestWithParam<fs::path> {};

TEST_P(TseCaseStudy, OldNewAndUpdateControllersSynthesiseAndVerify) {
  auto model = lts::compile_model_file(GetParam());
  ASSERT_TRUE(model.ok()) << GetParam();
  ASSERT_FALSE(model.updating_controllers().empty());
  for (const auto& c : model.controllers()) {
    auto r = synthesis::synthesise_in_model(model, c.name);
    ASSERT_TRUE(r.ok()) << c.name << ": " << r.reason();
    EXPECT_TRUE(r.value().realizable) << c.name << ": " << r.value().reason();
    ASSERT_TRUE(r.value().verification.has_value());
    EXPECT_TRUE(ama::synthesis::verified(r.value().verification))
        << c.name << ": " << ama::synthesis::describe(r.value().verification);
  }
  for (const auto& u : model.updating_controllers()) {
    auto r = synthesise_update_in_model(model, u.name);
    ASSERT_TRUE(r.ok()) << u.name << ": " << r.reason();
    const auto& o = r.value().outcome;
    if (GetParam().filename() == "2017-TSE-Industry.lts") {
      // The new mission reads NewTORDone, which the old controller does not track: only a controller
      // that knows the whole old run (MTSA's C_u) exists (tests/dcu/hot_swap_knowledge_test.cpp).
      EXPECT_FALSE(o.realizable);
      EXPECT_TRUE(o.history_dependent) << o.reason();
      EXPECT_TRUE(o.full_controller.has_value());
      continue;
    }
    ASSERT_TRUE(o.realizable) << u.name << ": " << o.reason();
    ASSERT_TRUE(o.verification.has_value());
    EXPECT_TRUE(ama::synthesis::verified(o.verification)) << u.name << ": " << ama::synthesis::describe(o.verification);
    EXPECT_EQ(o.update->state_map.size(), r.value().old_controller.lts().num_states());
  }
  // The composite of the update controller, as the model names it, satisfies the test formulas.
  int checked = 0;
  for (const auto& d : model.definitions()) {
    if (d.kind != lts::DefinitionKind::composite || d.name.find("UPDATE") == std::string::npos) continue;
    for (const char* f : {"TEST_FORMULA1", "TEST_FORMULA2", "TEST_FORMULA3"}) {
      if (!model.find_assert(f)) continue;
      auto check = lts::check_assert(model, f, d.name);
      ++checked;
      EXPECT_EQ(check.verdict, lts::AssertCheck::Verdict::holds)
          << d.name << " " << f << ": " << check.message << " trace size " << check.trace.size();
    }
  }
  if (model.find_assert("TEST_FORMULA1")) {
    EXPECT_GT(checked, 0) << "no update composite was checked";
  }
  std::cout << GetParam().filename().string() << ": " << checked << " test formulas checked\n";
}

INSTANTIATE_TEST_SUITE_P(Corpus, TseCaseStudy, ::testing::ValuesIn(case_studies()), [](const auto& param_info) {
  std::string n = param_info.param.stem().string();
  for (auto& ch : n)
    if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
});

}  // namespace
}  // namespace ama::dcu
