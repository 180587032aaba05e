# ama_logic: fluents, FLTL formulas, safety monitors and LTL model checking.
add_library(ama_logic STATIC src/formula.cpp src/nnf.cpp src/monitor.cpp src/fluent_tracker.cpp src/ltl_check.cpp)
target_include_directories(ama_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ama_logic PUBLIC ama_common PRIVATE ama_warnings)
target_link_libraries(ama_ground_all INTERFACE ama_logic)
ama_check_headers(TARGET ama_logic DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)

ama_add_gtest(logic_test SOURCES test/logic_test.cpp LIBS ama_logic)
