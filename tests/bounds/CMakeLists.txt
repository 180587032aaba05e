# Inputs whose nesting or length the user decides: long chains in models, deeply nested JSON in every
# file and package field; a located error or a result, never a crash (docs/spec-language.md "Limits",
# docs/wire.md "Limits").
ama_add_gtest(bounds_test SOURCES model_chains_test.cpp deep_json_test.cpp
  LIBS ama_onboard_core ama_onboard_modules ama_sim ama_station ama_discretizer ama_lts ama_common)

# Budgets of the ground's long work: state limit, memory budget, out of memory, read errors first.
ama_add_gtest(budget_test SOURCES budget_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(budget_test ama-ground)
