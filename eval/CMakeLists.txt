# Evaluation, out of the product: the peers Easel is compared with (peers/), the segmentation
# evaluation's protocol the benchmarks share (support/), and `easel-eval` (src/), the programs the
# docs' figures come from. `easel eval …` runs easel-eval; the `easel` binary links none of this.
add_subdirectory(peers)

# Trimaps from ground truth, scores, composites: `easel-eval segment` and
# bench/segmentation_bench.cpp share them.
add_library(easel_segment_eval STATIC support/segment_eval_support.cpp)
target_include_directories(easel_segment_eval PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/support")
target_link_libraries(easel_segment_eval PUBLIC opencv_core opencv_imgproc
                                         PRIVATE easel_warnings easel_sanitizers)
easel_use_pch(easel_segment_eval core)

file(GLOB eval_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_executable(easel-eval ${eval_srcs})
target_link_libraries(easel-eval PRIVATE easel_cli_common easel::pipeline easel::peer_hertzmann
                                         easel::segmentation_peers easel::colour_peers
                                         easel_segment_eval easel_warnings easel_sanitizers)
set_target_properties(easel-eval PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
easel_use_pch(easel-eval cli)
# `easel eval` finds it beside itself: build both whenever easel is built.
add_dependencies(easel easel-eval)

if(EASEL_BUILD_TESTS)
  easel_add_test_executable(easel_eval_unit_tests unit eval
    SOURCES tests/segment_eval_support_test.cpp LIBS easel_segment_eval opencv_core)
endif()
