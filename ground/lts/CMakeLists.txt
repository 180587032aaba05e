# ama_lts: semantic expansion of FSP to LTS, composition and operators, the compiled model.
add_library(ama_lts STATIC src/operators.cpp src/model.cpp src/model_expr.cpp src/model_process.cpp src/model_code.cpp src/model_composite.cpp
            src/model_formula.cpp src/model_tables.cpp)
target_include_directories(ama_lts PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ama_lts PUBLIC ama_common ama_spec ama_logic PRIVATE ama_warnings)
target_link_libraries(ama_ground_all INTERFACE ama_lts)
ama_check_headers(TARGET ama_lts DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)

ama_add_gtest(lts_test SOURCES test/lts_test.cpp test/model_test.cpp test/process_expansion_test.cpp LIBS ama_lts)

if(AMA_BUILD_BENCHMARKS)
  add_executable(ama_lts_bench bench/lts_bench.cpp)
  target_link_libraries(ama_lts_bench PRIVATE ama_lts ama_warnings)
  target_compile_definitions(ama_lts_bench PRIVATE AMA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
endif()
