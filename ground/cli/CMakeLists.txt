# ama-ground: one executable, one file per subcommand (each cmd_*.cpp registers itself).
file(GLOB AMA_GROUND_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(ama-ground main.cpp update_cli.cpp plot_setup.cpp ${AMA_GROUND_COMMANDS})
target_include_directories(ama-ground PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ama-ground PRIVATE ama_ground_all ama_dds ama_common ama_warnings)
# The commands that draw load the picture plugin from beside the executable: built with it, installed with it.
add_dependencies(ama-ground ama_viewer_plugin)
install(TARGETS ama-ground RUNTIME DESTINATION bin)

# ama_startup_bench: ama-ground's start-up as whole processes (a program that prints figures, not a test).
if(AMA_BUILD_BENCHMARKS)
  add_executable(ama_startup_bench bench/startup_bench.cpp)
  target_link_libraries(ama_startup_bench PRIVATE ama_warnings)
  target_compile_definitions(ama_startup_bench PRIVATE AMA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  add_dependencies(ama_startup_bench ama-ground)
endif()
