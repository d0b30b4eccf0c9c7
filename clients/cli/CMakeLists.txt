# The segmentation evaluation's protocol (trimaps from ground truth, scores, composites): the CLI's
# `eval segment` and bench/segmentation_bench.cpp share it.
add_library(easel_segment_eval STATIC src/segment_eval_support.cpp)
target_include_directories(easel_segment_eval PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(easel_segment_eval PUBLIC opencv_core opencv_imgproc
                                         PRIVATE easel_warnings easel_sanitizers)
file(GLOB cli_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
list(FILTER cli_srcs EXCLUDE REGEX "segment_eval_support\\.cpp$")
add_executable(easel ${cli_srcs})
target_link_libraries(easel PRIVATE easel::pipeline easel::server easel::peer_hertzmann easel::segmentation_peers easel_segment_eval
                                    CLI11::CLI11 easel_warnings easel_sanitizers)
# The CLI binary sits at the top of the build tree so scripts and tests find it in one place.
set_target_properties(easel PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
easel_use_pch(easel cli)
easel_use_pch(easel_segment_eval core)
# The client commands (submit, watch, get, cancel, pause, resume) speak HTTP/WebSocket with Beast;
# GCC 12 at -O3 warns falsely inside Asio there (-Wnull-dereference), as in server/CMakeLists.txt.
target_link_libraries(easel PRIVATE Boost::headers)
set_source_files_properties(src/api_client.cpp PROPERTIES
  COMPILE_DEFINITIONS "BOOST_ASIO_NO_DEPRECATED;BOOST_BEAST_USE_STD_STRING_VIEW"
  COMPILE_OPTIONS "-Wno-null-dereference;-Wno-restrict")
if(EASEL_BUILD_TESTS)
  add_test(NAME integration.cli.client_commands
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/tests/client_commands_test.sh" "$<TARGET_FILE:easel>"
                   "${PROJECT_SOURCE_DIR}")
  set_tests_properties(integration.cli.client_commands PROPERTIES LABELS integration TIMEOUT 300)
endif()
