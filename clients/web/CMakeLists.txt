# The dashboard has nothing to compile; this registers its browser tests (label e2e). Each test
# file starts its own `easel serve` and headless Chromium; screenshots go to
# <build>/test-artifacts/e2e/. Skipped (exit 77) without chromium or node_modules.
if(EASEL_BUILD_TESTS)
  set(easel_e2e_artifacts "${PROJECT_BINARY_DIR}/test-artifacts/e2e")
  foreach(name dashboard replay restart auth_controls recording arm_live calibration captures editor fleet)
    add_test(NAME e2e.web.${name}
             COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/tests/run-e2e.sh" "${name}.test.mjs")
    set_tests_properties(e2e.web.${name} PROPERTIES
      LABELS e2e
      SKIP_RETURN_CODE 77
      TIMEOUT 150
      # One browser and one pipeline at a time: the tests measure nothing, but a 2-core host
      # running four painting jobs at once would push each past its own deadlines.
      RESOURCE_LOCK easel_e2e
      ENVIRONMENT "EASEL_BIN=$<TARGET_FILE:easel>;EASEL_E2E_ARTIFACTS=${easel_e2e_artifacts};EASEL_TEST_POSTGRES=$<TARGET_FILE:easel-test-postgres>")
  endforeach()
  # scripts/e2e (the Python example and the recording's browser test, as the compose e2e
  # service runs them) against a local `easel serve --arm sim`.
  add_test(NAME e2e.script
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/tests/e2e_local_server.sh" "$<TARGET_FILE:easel>"
                   "${PROJECT_SOURCE_DIR}")
  set_tests_properties(e2e.script PROPERTIES
    LABELS e2e
    SKIP_RETURN_CODE 77
    TIMEOUT 240
    RESOURCE_LOCK easel_e2e
    ENVIRONMENT "EASEL_E2E_ARTIFACTS=${easel_e2e_artifacts}/script")
endif()
