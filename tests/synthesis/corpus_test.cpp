// ../shared/corpus/mtsa/gr1: realizable/ models give a verified controller whose Sys satisfies
// Check; unrealizable/ models give none.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "ama/lts/model.hpp"
#include "ama/synthesis/model_spec.hpp"

namespace ama::synthesis {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> corpus(const char* folder) {
  std::vector<std::string> files;
  const fs::path dir = fs::path(AMA_SHARED_DIR) / "corpus/mtsa/gr1" / folder;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  return files;
}

std::string name_of(const testing::TestParamInfo<std::string>& info) {
  std::string n = info.param.substr(0, info.param.find('.'));
  std::replace_if(
      n.begin(), n.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
  return n;
}

lts::CompiledModel load(const char* folder, const std::string& file) {
  // Some of MTSA's test models refer to local processes they never define (GR1Test25's `b -> D`);
  // their known answers are those of reading them as STOP.
  lts::CompileOptions options;
  options.undefined_as_stop = true;
  auto model = lts::compile_model_file(fs::path(AMA_SHARED_DIR) / "corpus/mtsa/gr1" / folder / file, options);
  std::string diags;
  for (const auto& d : model.diagnostics()) diags += spec::format(d) + "\n";
  EXPECT_TRUE(model.ok()) << diags;
  return model;
}

class Realizable : public testing::TestWithParam<std::string> {};
class Unrealizable : public testing::TestWithParam<std::string> {};

TEST_P(Realizable, ControllerExistsIsVerifiedAndCheckHoldsOnSys) {
  auto model = load("realizable", GetParam());
  ASSERT_TRUE(model.ok());
  auto out = synthesise_in_model(model, "DirectedController");
  ASSERT_TRUE(out.ok()) << out.reason();
  ASSERT_TRUE(out.value().realizable) << out.value().reason();
  ASSERT_TRUE(out.value().verification);
  EXPECT_TRUE(ama::synthesis::verified(out.value().verification)) << ama::synthesis::describe(out.value().verification);
  const auto check = lts::check_assert(model, "Check", "Sys");
  std::string trace;
  for (std::size_t i = 0; i < check.trace.size(); ++i)
    trace += (i == check.loop_start ? " | cycle: " : " ") + check.trace[i];
  EXPECT_EQ(check.verdict, lts::AssertCheck::Verdict::holds)
      << "Check on Sys: " << check.message << " counterexample:" << trace;
}

TEST_P(Unrealizable, NoControllerAndAReason) {
  auto model = load("unrealizable", GetParam());
  ASSERT_TRUE(model.ok());
  auto out = synthesise_in_model(model, "DirectedController");
  ASSERT_TRUE(out.ok()) << out.reason();
  EXPECT_FALSE(out.value().realizable);
  EXPECT_FALSE(out.value().controller.has_value());
  ASSERT_TRUE(out.value().explanation);
  EXPECT_NE(out.value().explanation->kind, LossKind::none);
  EXPECT_FALSE(out.value().reason().empty());
}

INSTANTIATE_TEST_SUITE_P(Gr1, Realizable, testing::ValuesIn(corpus("realizable")), name_of);
INSTANTIATE_TEST_SUITE_P(Gr1, Unrealizable, testing::ValuesIn(corpus("unrealizable")), name_of);

TEST(Corpus, HasTheExpectedNumberOfModels) {
  EXPECT_EQ(corpus("realizable").size(), 35U);
  EXPECT_EQ(corpus("unrealizable").size(), 25U);
}

}  // namespace
}  // namespace ama::synthesis
