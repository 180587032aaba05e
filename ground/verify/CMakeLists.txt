# ama_verify: the independent verifier of controllers and updates (closed loops explored explicitly).
add_library(ama_verify STATIC src/closed_loop.cpp src/update_loop.cpp)
target_include_directories(ama_verify PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ama_verify PUBLIC ama_common ama_logic PRIVATE ama_warnings)
target_link_libraries(ama_ground_all INTERFACE ama_verify)

# The way in from compiled models (ground/lts), beside the solver's.
add_library(ama_verify_model STATIC src/model_loop.cpp)
target_link_libraries(ama_verify_model PUBLIC ama_verify ama_lts PRIVATE ama_warnings)
target_link_libraries(ama_ground_all INTERFACE ama_verify_model)
ama_check_headers(TARGET ama_verify_model DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)

ama_add_gtest(verify_test SOURCES test/closed_loop_test.cpp LIBS ama_verify ama_lts)
