easel_add_module(perception DEPENDS easel::core ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json)
# The unit tests also reach the private helpers under src/ (segmentation/bucket_queue.hpp).
if(TARGET easel_perception_unit_tests)
  target_include_directories(easel_perception_unit_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
endif()
