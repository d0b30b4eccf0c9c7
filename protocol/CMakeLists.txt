easel_add_module(protocol DEPENDS easel::core nlohmann_json::nlohmann_json)
if(EASEL_BUILD_TESTS)
  # The OpenAPI document is linted with the pinned @redocly/cli (protocol/package.json, installed by
  # scripts/install-deps with `npm ci`). When the tools are absent the test reports itself as skipped.
  add_test(NAME unit.protocol.openapi_lint
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/tests/lint-openapi.sh" "${CMAKE_CURRENT_SOURCE_DIR}")
  set_tests_properties(unit.protocol.openapi_lint PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)
  # The checker the server's integration tests run on their traffic fails on injected drift.
  add_test(NAME unit.protocol.traffic_checker
           COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/tests/check_traffic_test.py")
  set_tests_properties(unit.protocol.traffic_checker PROPERTIES LABELS unit TIMEOUT 60)
  # The dashboard's and the Python client's event types are the document's, spelled in one place.
  add_test(NAME unit.protocol.client_event_types
           COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/tests/client_event_types_test.py"
                   "${PROJECT_SOURCE_DIR}")
  set_tests_properties(unit.protocol.client_event_types PROPERTIES LABELS unit TIMEOUT 60)
endif()
