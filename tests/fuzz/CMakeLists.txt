# Fuzz targets (docs/building.md, "Fuzzing"). The targets are a library built in every preset;
# fuzz_replay_test replays the kept inputs (regressions/<target>/, seeds/<target>/) through them in
# the normal test suite, and the `fuzz` preset (AMA_FUZZ, clang) links one libFuzzer program per
# target, ama_fuzz_<target>, that deploy/fuzz.sh runs.
set(AMA_FUZZ_TARGETS fsp mission modules world controller_file wire_controller wire_update wire_module wire_command)

add_library(ama_fuzz_targets STATIC text_targets.cpp wire_targets.cpp)
target_link_libraries(ama_fuzz_targets PUBLIC ama_lts ama_discretizer ama_station ama_sim ama_common
  PRIVATE ama_warnings)

if(AMA_FUZZ)
  foreach(t ${AMA_FUZZ_TARGETS})
    add_executable(ama_fuzz_${t} fuzz_main.cpp)
    target_compile_definitions(ama_fuzz_${t} PRIVATE AMA_FUZZ_TARGET=${t})
    target_link_libraries(ama_fuzz_${t} PRIVATE ama_fuzz_targets)
    target_link_options(ama_fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
  add_custom_target(ama_fuzz_all)
  foreach(t ${AMA_FUZZ_TARGETS})
    add_dependencies(ama_fuzz_all ama_fuzz_${t})
  endforeach()
else()
  ama_add_gtest(fuzz_replay_test SOURCES fuzz_replay_test.cpp LIBS ama_fuzz_targets)
endif()
