# ama_onboard_core: the onboard process without DDS (runtime, launch, durable storage, package
# handling); ama-onboard adds the DDS side and the vehicle links (in-process simulator, DDS client).
add_library(ama_onboard_core STATIC onboard_core.cpp)
target_include_directories(ama_onboard_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ama_onboard_core PUBLIC ama_onboard_runtime ama_onboard_vision ama_onboard_store ama_common
  PRIVATE ama_warnings)

# ama_onboard_guard: who may change what the vehicle flies (signatures, sequence numbers, rate limits).
add_library(ama_onboard_guard STATIC package_guard.cpp)
target_include_directories(ama_onboard_guard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ama_onboard_guard PUBLIC ama_dds ama_common PRIVATE ama_warnings)
ama_add_gtest(onboard_guard_test SOURCES package_guard_test.cpp LIBS ama_onboard_guard ama_test_support)

# The vehicle: over DDS (ama_vehicle_dds), or the in-process simulator from its plugin, loaded only
# with --sim (ama-onboard links no physics).
add_executable(ama-onboard main.cpp onboard_node.cpp flight_record.cpp)
target_link_libraries(ama-onboard PRIVATE ama_onboard_guard ama_onboard_core ama_vehicle_dds ama_sim_vehicle_loader
  ama_dds ama_common ama_warnings)
add_dependencies(ama-onboard ama_sim_vehicle)
