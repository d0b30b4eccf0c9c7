# Helpers shared by every test executable: temporary folders and the evaluation-data location.
add_library(easel_test_support STATIC src/test_support.cpp)
target_include_directories(easel_test_support PUBLIC include)
target_link_libraries(easel_test_support PUBLIC GTest::gtest PRIVATE easel_warnings easel_sanitizers)
target_compile_definitions(easel_test_support PRIVATE
  EASEL_SHARED_DIR_DEFAULT="${EASEL_SHARED_DIR}"
  EASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
