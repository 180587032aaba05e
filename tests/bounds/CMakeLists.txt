# Inputs whose nesting or length the user decides: long chains in models, deeply nested JSON in every
# file and package field; a located error or a result, never a crash (docs/spec-language.md "Limits",
# docs/wire.md "Limits").
ama_add_gtest(bounds_test SOURCES model_chains_test.cpp deep_json_test.cpp
  LIBS ama_onboard_core ama_onboard_modules ama_sim ama_station ama_discretizer ama_lts ama_common)
