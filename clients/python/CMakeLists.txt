# The Python client, tested against a live `easel serve` (label integration).
if(EASEL_BUILD_TESTS)
  add_test(NAME integration.python.paint_sample
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/tests/paint_sample_test.sh" "$<TARGET_FILE:easel>"
                   "${PROJECT_SOURCE_DIR}")
  set_tests_properties(integration.python.paint_sample PROPERTIES LABELS integration
                       SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
if(EASEL_BUILD_TESTS)
  add_test(NAME integration.python.client
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/tests/client_test.sh" "$<TARGET_FILE:easel>"
                   "${PROJECT_SOURCE_DIR}")
  set_tests_properties(integration.python.client PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                       TIMEOUT 300)
endif()
