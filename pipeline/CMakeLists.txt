configure_file(version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/easel/pipeline/version.hpp" @ONLY)
easel_add_module(pipeline
  DEPENDS easel::sim easel::robot easel::planning easel::perception nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  PRIVATE_DEPENDS Threads::Threads)
target_include_directories(easel_pipeline PUBLIC "${CMAKE_CURRENT_BINARY_DIR}/generated")
# The source tree is the last place resources (assets/, clients/web/) are looked for at run time.
# Only resources.cpp sees the path: a clone in another folder then recompiles that file alone
# (the compiler cache keys on the command line, cmake/EaselCompilerCache.cmake).
set_source_files_properties(src/resources.cpp PROPERTIES
                            COMPILE_DEFINITIONS "EASEL_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
