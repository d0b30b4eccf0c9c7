easel_add_module(perception DEPENDS ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json)
