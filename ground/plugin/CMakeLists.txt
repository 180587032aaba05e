# ama_plugin: loading the ground programs' plugins (shared objects beside the executable) with dlopen.
add_library(ama_plugin STATIC src/plugin.cpp)
target_include_directories(ama_plugin PUBLIC include)
target_link_libraries(ama_plugin PUBLIC ama_common PRIVATE ${CMAKE_DL_LIBS} ama_warnings)
ama_check_headers(TARGET ama_plugin DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)
