# ama-ground: one executable, one file per subcommand (each cmd_*.cpp registers itself).
# The commands that talk to vehicles or sign (Cyclone DDS, OpenSSL) are the station plugin,
# libama_station_plugin.so, loaded with dlopen from beside the executable when one of them runs;
# ama-ground keeps their help (station_commands.cpp) and links neither DDS nor OpenSSL.
set(AMA_GROUND_STATION_COMMANDS cmd_command.cpp cmd_deploy.cpp cmd_keygen.cpp cmd_serve.cpp cmd_update.cpp cmd_upload.cpp
                                 cmd_watch.cpp)
file(GLOB AMA_GROUND_COMMANDS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} cmd_*.cpp)
list(REMOVE_ITEM AMA_GROUND_COMMANDS ${AMA_GROUND_STATION_COMMANDS})

# The picture's frame from a mission or modules file: render (in the executable) and watch --png (in the plugin).
add_library(ama_ground_plot_setup STATIC plot_setup.cpp)
target_include_directories(ama_ground_plot_setup PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ama_ground_plot_setup PUBLIC ama_viewer ama_station_files ama_discretizer ama_common PRIVATE ama_warnings)

add_executable(ama-ground main.cpp update_cli.cpp station_commands.cpp ${AMA_GROUND_COMMANDS})
target_include_directories(ama-ground PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ama-ground PRIVATE ama_ground_all ama_ground_plot_setup ama_common ama_warnings)
# The plugins are loaded from beside the executable: built with it, installed with it.
add_dependencies(ama-ground ama_viewer_plugin ama_station_plugin)
install(TARGETS ama-ground RUNTIME DESTINATION bin)

# The live view of `serve` (in the plugin): the fleet's state as JSON and the HTTP server (Debian's
# cpp-httplib, libcpp-httplib-dev, with its pkg-config flags) with the page, its script and style
# embedded as byte arrays (embed_assets.cmake).
find_package(PkgConfig REQUIRED)
pkg_check_modules(AMA_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
set(AMA_LIVE_ASSETS index.html app.js style.css)
list(TRANSFORM AMA_LIVE_ASSETS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/live/ OUTPUT_VARIABLE AMA_LIVE_ASSET_FILES)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/live_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/live_assets.cpp
          "-DSOURCES=kIndexHtml=${CMAKE_CURRENT_SOURCE_DIR}/live/index.html\;kAppJs=${CMAKE_CURRENT_SOURCE_DIR}/live/app.js\;kStyleCss=${CMAKE_CURRENT_SOURCE_DIR}/live/style.css"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/live/embed_assets.cmake
  DEPENDS ${AMA_LIVE_ASSET_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/live/embed_assets.cmake
  COMMENT "Embedding the live view's page")
add_library(ama_ground_live STATIC live/live_view.cpp live/live_server.cpp ${CMAKE_CURRENT_BINARY_DIR}/live_assets.cpp)
target_include_directories(ama_ground_live PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/live)
target_link_libraries(ama_ground_live PUBLIC ama_station_files ama_common nlohmann_json::nlohmann_json
                                      PRIVATE PkgConfig::AMA_HTTPLIB ama_discretizer ama_dds Threads::Threads ama_warnings)
set_target_properties(ama_ground_live PROPERTIES POSITION_INDEPENDENT_CODE ON)
ama_check_headers(TARGET ama_ground_live DIR ${CMAKE_CURRENT_SOURCE_DIR}/live)
# The HTTP API in-process on an ephemeral port (no DDS: the actions are recorded, not run).
ama_add_gtest(live_server_test SOURCES test/live_server_test.cpp
  LIBS ama_ground_live ama_station_files ama_common PkgConfig::AMA_HTTPLIB)

# The station plugin: only its two entry points are visible; nothing of the static libraries inside.
add_library(ama_station_plugin MODULE station_plugin.cpp ${AMA_GROUND_STATION_COMMANDS})
target_include_directories(ama_station_plugin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ama_station_plugin PRIVATE ama_ground_all ama_ground_plot_setup ama_ground_live ama_station ama_dds ama_common
                                                 ama_common ama_warnings)
target_link_options(ama_station_plugin PRIVATE -Wl,--exclude-libs,ALL)
set_target_properties(ama_station_plugin PROPERTIES
  OUTPUT_NAME ama_station_plugin
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
install(TARGETS ama_station_plugin LIBRARY DESTINATION bin)

# ama_startup_bench: ama-ground's start-up as whole processes (a program that prints figures, not a test).
if(AMA_BUILD_BENCHMARKS)
  add_executable(ama_startup_bench bench/startup_bench.cpp)
  target_link_libraries(ama_startup_bench PRIVATE ama_warnings)
  target_compile_definitions(ama_startup_bench PRIVATE AMA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  add_dependencies(ama_startup_bench ama-ground)
endif()
