configure_file(version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/easel/pipeline/version.hpp" @ONLY)
easel_add_module(pipeline
  DEPENDS easel::sim easel::robot easel::planning easel::perception nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  PRIVATE_DEPENDS Threads::Threads)
target_include_directories(easel_pipeline PUBLIC "${CMAKE_CURRENT_BINARY_DIR}/generated")
# The source tree is the last place resources (assets/, clients/web/) are looked for at run time.
target_compile_definitions(easel_pipeline PRIVATE EASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
