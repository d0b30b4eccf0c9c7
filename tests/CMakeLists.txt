# Cross-module tests: the `easel` command end to end. Module tests live in <module>/tests/.
easel_add_test_executable(easel_cli_integration_tests integration cli
  SOURCES integration/cli_run_test.cpp integration/cli_arm_test.cpp integration/cli_calibrate_test.cpp
          integration/cli_calibrate_colour_test.cpp integration/cli_studio_test.cpp
          integration/cli_scene_test.cpp integration/cli_eval_colour_test.cpp
          integration/cli_eval_segment_test.cpp
  LIBS easel::pipeline easel_robot_testing)
# The binary's path lives in one generated file, so the test sources compile the same in every
# clone and the compiler cache serves them (cmake/EaselCompilerCache.cmake).
file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/cli_path.cpp" CONTENT
     "namespace easel::testing::cli {\nconst char* cli_path() { return \"$<TARGET_FILE:easel>\"; }\n}\n")
target_sources(easel_cli_integration_tests PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/cli_path.cpp")
add_dependencies(easel_cli_integration_tests easel)

# The README's figures for its main job (the sample on the simulated arm), from the job itself.
add_test(NAME integration.readme_sample_figures
         COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/integration/readme_sample_figures.py"
                 "$<TARGET_FILE:easel>" "${PROJECT_SOURCE_DIR}")
set_tests_properties(integration.readme_sample_figures PROPERTIES LABELS integration TIMEOUT 600)

# Fault injection against a real `easel serve` (kill -9 mid-job, RLIMIT_FSIZE as a full disk, a
# read-only data directory, slowloris, the arm link cut mid-paint against easel_fake_ur):
# tests/fault/fault_injection.py, docs/reliability.md.
add_test(NAME integration.fault_injection
         COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/fault/fault_injection.py" "$<TARGET_FILE:easel>"
                 --fake-ur "$<TARGET_FILE:easel_fake_ur>")
set_tests_properties(integration.fault_injection PROPERTIES LABELS "integration;fault" TIMEOUT 900)
