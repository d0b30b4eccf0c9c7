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
if(TARGET easel_pipeline_unit_tests)
  # The unit tests also cover internal pieces of the stages (the paint stage's pace).
  target_include_directories(easel_pipeline_unit_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
  # The paint stage's pause and cancel on a GRBL machine: the fake GRBL (arm_control_test.cpp).
  if(TARGET easel_robot_testing)
    target_link_libraries(easel_pipeline_unit_tests PRIVATE easel_robot_testing)
  endif()
endif()
