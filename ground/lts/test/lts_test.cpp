#include <gtest/gtest.h>

#include "ama/lts/operators.hpp"

namespace {

using namespace ama;

struct Fixture {
  Alphabet alpha;
  LabelId tau = alpha.intern("tau"), a = alpha.intern("a"), b = alpha.intern("b"), c = alpha.intern("c");
};

Lts cycle(std::vector<LabelId> labels) {
  LtsBuilder bld(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i)
    bld.add_transition(static_cast<StateId>(i), labels[i], static_cast<StateId>((i + 1) % labels.size()));
  return std::move(bld).build();
}

TEST(Operators, ComposeSynchronisesSharedAndInterleavesOthers) {
  Fixture f;
  const Lts p = cycle({f.a, f.b}), q = cycle({f.b, f.c});
  auto r = lts::compose({&p, &q}, f.tau);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value().num_states(), 4u);
  EXPECT_EQ(r.value().num_transitions(), 5u);
}

TEST(Operators, ComposeErrorIsAbsorbing) {
  Fixture f;
  LtsBuilder bld(2);
  bld.add_transition(0, f.a, 1);
  bld.set_error_state(1);
  const Lts e = std::move(bld).build();
  const Lts q = cycle({f.b});
  auto r = lts::compose({&e, &q}, f.tau);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(lts::error_reachable(r.value()));
  EXPECT_EQ(r.value().num_states(), 2u);
  const auto err = *r.value().error_state();
  EXPECT_TRUE(r.value().out(err).empty());
}

TEST(Operators, ComposeStateLimit) {
  Fixture f;
  std::vector<Lts> parts;
  for (int i = 0; i < 12; ++i)
    parts.push_back(cycle({f.alpha.intern("x" + std::to_string(i)), f.alpha.intern("y" + std::to_string(i))}));
  std::vector<const Lts*> ptrs;
  for (const auto& p : parts) ptrs.push_back(&p);
  auto r = lts::compose(ptrs, f.tau, 1000);
  EXPECT_FALSE(r.ok());
  auto full = lts::compose(ptrs, f.tau);
  ASSERT_TRUE(full.ok());
  EXPECT_EQ(full.value().num_states(), 4096u);
}

TEST(Operators, MinimiseStrong) {
  Fixture f;
  // 0 -a-> 1 -b-> 0 and 0 -a-> 2 -b-> 0: states 1 and 2 are bisimilar.
  LtsBuilder bld(3);
  bld.add_transition(0, f.a, 1);
  bld.add_transition(0, f.a, 2);
  bld.add_transition(1, f.b, 0);
  bld.add_transition(2, f.b, 0);
  const auto m = lts::minimise(std::move(bld).build(), f.tau);
  EXPECT_EQ(m.num_states(), 2u);
  EXPECT_EQ(m.num_transitions(), 2u);
}

TEST(Operators, DeterminiseAndProperty) {
  Fixture f;
  LtsBuilder bld(3);
  bld.add_transition(0, f.a, 1);
  bld.add_transition(0, f.a, 2);
  bld.add_transition(1, f.b, 0);
  bld.add_transition(2, f.c, 0);
  const Lts nd = std::move(bld).build();
  const auto d = lts::determinise(nd, f.tau, false);
  EXPECT_EQ(d.num_states(), 2u);
  EXPECT_EQ(d.num_transitions(), 3u);
  const auto p = lts::make_property(nd, f.tau);
  ASSERT_TRUE(p.error_state().has_value());
  EXPECT_EQ(p.num_states(), 3u);  // {0}, {1,2}, ERROR
  // {0}: a ok, b,c -> ERROR; {1,2}: b, c ok, a -> ERROR
  EXPECT_EQ(p.num_transitions(), 6u);
}

TEST(Operators, HideAndRelabel) {
  Fixture f;
  const Lts p = cycle({f.a, f.b});
  const auto h = lts::hide(p, {f.b}, f.tau);
  EXPECT_FALSE(h.has_label(f.b));
  EXPECT_TRUE(h.has_label(f.tau));
  const auto r = lts::relabel(p, {{f.a, f.c}});
  EXPECT_TRUE(r.has_label(f.c));
  EXPECT_FALSE(r.has_label(f.a));
  const auto pr = lts::prioritise(cycle({f.a}), {f.a}, true);
  EXPECT_EQ(pr.num_transitions(), 1u);
}

}  // namespace
