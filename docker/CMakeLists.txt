# Lint of docker/Dockerfile and docker/compose.yaml (tools/docker-lint/lint.sh, label lint).
# Skipped (exit 77) when node or tools/docker-lint/node_modules is absent.
#
# The images built and the compose file run with podman (docker/tests/container_e2e.sh, label
# container; `make test-containers`): base images from the Debian archive, cached outside the build
# in ~/.cache/easel/containers (docker/podman-env.sh), the runtime image from this build's `easel`,
# the e2e service against the compose server, the data surviving a new server container, and the
# fleet profile (PostgreSQL and two nodes: docker/tests/fleet_check.py, the e2e service against a
# node). Skipped (exit 77) only when podman cannot run containers on the host. One browser and one
# pipeline at a time with the other e2e tests (RESOURCE_LOCK). Its time, cold and warm:
# docs/development.md (before the fleet part) and docker/README.md (with it, warm).
if(EASEL_BUILD_TESTS)
  add_test(NAME lint.docker COMMAND "${PROJECT_SOURCE_DIR}/tools/docker-lint/lint.sh")
  set_tests_properties(lint.docker PROPERTIES LABELS lint SKIP_RETURN_CODE 77 TIMEOUT 60)

  add_test(NAME container.e2e
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/tests/container_e2e.sh" "${PROJECT_BINARY_DIR}"
                   "${PROJECT_BINARY_DIR}/test-artifacts/container")
  set_tests_properties(container.e2e PROPERTIES
    LABELS container
    SKIP_RETURN_CODE 77
    TIMEOUT 1200
    RESOURCE_LOCK easel_e2e
    # The staged tree is this build's easel; CTest builds nothing, so the test depends on it being built.
    REQUIRED_FILES "$<TARGET_FILE:easel>")
endif()
