configure_file(version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/easel/pipeline/version.hpp" @ONLY)
easel_add_module(pipeline
  DEPENDS easel::planning easel::perception nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  PRIVATE_DEPENDS Threads::Threads)
target_include_directories(easel_pipeline PUBLIC "${CMAKE_CURRENT_BINARY_DIR}/generated")
