#include "ama/synthesis/synthesise.hpp"

#include <chrono>

#include "game_detail.hpp"

namespace ama::synthesis {

std::string SynthesisOutcome::reason() const {
  if (realizable) return "realizable";
  return explanation ? explanation->summary() : "unrealizable";
}

Result<SynthesisOutcome> synthesise(const GameSpec& spec, const SynthesisOptions& options) {
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  if (!spec.plant_parts.empty()) return synthesise_on_the_fly(spec, options);
  SynthesisOutcome out;
  const auto t0 = Clock::now();
  auto built = build_game(spec, options.progress);
  if (!built) return Failure{built.reason()};
  const auto t1 = Clock::now();
  const Game& game = built.value().game;
  out.game_states = game.num_states();
  out.game_transitions = game.num_transitions();
  out.game_bytes = built.value().memory_bytes();
  const Gr1Solution solution = solve_gr1(game, options.progress);
  const auto t2 = Clock::now();
  out.build_seconds = seconds(t0, t1);
  out.solve_seconds = seconds(t1, t2);
  out.realizable = solution.realizable(game);
  out.solver_rounds = solution.outer_rounds;
  out.solver_iterations = solution.inner_iterations;
  if (!out.realizable) {
    out.explanation = explain_unrealizable(built.value(), solution, &spec);
    // Name the requirements to blame (smaller games; only for games of moderate size).
    if (options.diagnose && out.game_states <= 1'000'000) out.explanation->culprits = diagnose_unrealizable(spec);
    return out;
  }
  if (auto e = detail::add_controller(out, game, solution, spec, spec.plant.alphabet(), options.verify))
    return Failure{*e};
  out.extract_seconds = seconds(t2, Clock::now());
  return out;
}

std::optional<std::string> detail::add_controller(SynthesisOutcome& out, const Game& game, const Gr1Solution& solution,
                                                  const GameSpec& spec, const std::vector<LabelId>& plant_alphabet,
                                                  bool check) {
  auto extracted = extract_controller(game, solution, spec.name, plant_alphabet);
  if (!extracted) return extracted.reason();
  out.controller_states = extracted.value().states;
  out.controller_transitions = extracted.value().transitions;
  out.controller = std::move(extracted.value().controller);
  if (check) out.verification = verify(spec, *out.controller);
  return std::nullopt;
}

}  // namespace ama::synthesis
