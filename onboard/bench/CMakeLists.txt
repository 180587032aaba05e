# ama_onboard_bench: timings of the onboard core (a program that prints figures, not a test).
if(AMA_BUILD_BENCHMARKS)
  add_executable(ama_onboard_bench onboard_bench.cpp)
  target_link_libraries(ama_onboard_bench PRIVATE ama_onboard_update ama_onboard_test_support ama_dds ama_common ama_warnings)
endif()
