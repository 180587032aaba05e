# ama_spec: lexer, parser and diagnostics of MTSA's FSP dialect.
add_library(ama_spec STATIC src/lexer.cpp src/parser.cpp)
target_include_directories(ama_spec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ama_spec PRIVATE ama_warnings)
target_link_libraries(ama_ground_all INTERFACE ama_spec)
ama_check_headers(TARGET ama_spec DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)

ama_add_gtest(spec_test SOURCES test/parser_test.cpp LIBS ama_spec)
