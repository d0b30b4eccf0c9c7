# Lint of docker/Dockerfile and docker/compose.yaml (tools/docker-lint/lint.sh, label lint).
# Skipped (exit 77) when node or tools/docker-lint/node_modules is absent. Building the images
# needs a Docker engine and is not part of the test suite (see docker/README.md).
if(EASEL_BUILD_TESTS)
  add_test(NAME lint.docker COMMAND "${PROJECT_SOURCE_DIR}/tools/docker-lint/lint.sh")
  set_tests_properties(lint.docker PROPERTIES LABELS lint SKIP_RETURN_CODE 77 TIMEOUT 60)
endif()
