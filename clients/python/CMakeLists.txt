# The Python client, tested against a live `easel serve` (label integration).
if(EASEL_BUILD_TESTS)
  foreach(case paint_sample client)
    add_test(NAME integration.python.${case}
             COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/tests/live_test.sh" "$<TARGET_FILE:easel>"
                     "${PROJECT_SOURCE_DIR}" ${case})
    set_tests_properties(integration.python.${case} PROPERTIES LABELS integration
                         SKIP_RETURN_CODE 77 TIMEOUT 300)
  endforeach()
endif()
