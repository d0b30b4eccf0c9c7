# Helpers shared by every test executable: temporary folders and the evaluation-data location.
add_library(easel_test_support STATIC src/test_support.cpp)
target_include_directories(easel_test_support PUBLIC include)
target_link_libraries(easel_test_support PUBLIC GTest::gtest PRIVATE easel_warnings easel_sanitizers)
target_compile_definitions(easel_test_support PRIVATE
  EASEL_SHARED_DIR_DEFAULT="${EASEL_SHARED_DIR}"
  EASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A PostgreSQL server of a test's own (include/easel/testing/postgres_server.hpp): for the tests
# of the PostgreSQL job store and of servers sharing one.
add_library(easel_test_postgres STATIC src/postgres_server.cpp)
target_include_directories(easel_test_postgres PUBLIC include)
target_link_libraries(easel_test_postgres PUBLIC PkgConfig::LIBPQ
                      PRIVATE easel_warnings easel_sanitizers)
add_executable(easel-test-postgres src/postgres_main.cpp)
target_link_libraries(easel-test-postgres PRIVATE easel_test_postgres easel_warnings
                                                  easel_sanitizers)
set_target_properties(easel-test-postgres PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                     "${PROJECT_BINARY_DIR}/bin")
