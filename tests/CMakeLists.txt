# Cross-module tests: the `easel` command end to end. Module tests live in <module>/tests/.
easel_add_test_executable(easel_cli_integration_tests integration
  SOURCES integration/cli_run_test.cpp integration/cli_arm_test.cpp integration/cli_studio_test.cpp
  LIBS easel::pipeline easel_robot_testing)
target_compile_definitions(easel_cli_integration_tests PRIVATE EASEL_CLI_PATH="$<TARGET_FILE:easel>")
add_dependencies(easel_cli_integration_tests easel)
