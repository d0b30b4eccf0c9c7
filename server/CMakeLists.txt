# Every response and event the integration tests receive is checked against the OpenAPI document
# (server/tests/integration/protocol_traffic.hpp, protocol/tests/check_traffic.py).
set(EASEL_TEST_ENVIRONMENT
    "EASEL_PROTOCOL_CHECK=python3 '${PROJECT_SOURCE_DIR}/protocol/tests/check_traffic.py' --spec '${PROJECT_SOURCE_DIR}/protocol/openapi.yaml'")
easel_add_module(server
  DEPENDS easel::pipeline easel::protocol
  PRIVATE_DEPENDS Boost::headers SQLite::SQLite3 PkgConfig::LIBPQ Threads::Threads
  PCH server)
unset(EASEL_TEST_ENVIRONMENT)
# Asio without the deprecated interfaces keeps the strand/executor model explicit (ECOSYSTEM.md §1.3).
target_compile_definitions(easel_server PRIVATE BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)
# GCC 12 at -O3 reports -Wnull-dereference inside Asio's scheduler and nlohmann's getters after
# inlining (the pointers are checked on other paths); the warning stays on for every other module.
# Set per source so it comes after the shared warning flags on the command line.
file(GLOB_RECURSE server_all_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp")
set_source_files_properties(${server_all_srcs} PROPERTIES COMPILE_OPTIONS
                            "-Wno-null-dereference;${EASEL_ASIO_TSAN_OPTIONS}")
# The tests build many strings as "literal" + std::to_string(...), on which GCC 12 at -O3 warns
# falsely (-Wrestrict, GCC PR 105651).
file(GLOB_RECURSE server_test_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp")
set_source_files_properties(${server_test_srcs} PROPERTIES COMPILE_OPTIONS
                            "-Wno-null-dereference;-Wno-restrict;${EASEL_ASIO_TSAN_OPTIONS}")
if(TARGET easel_server_integration_tests)
  target_compile_definitions(easel_server_integration_tests PRIVATE BOOST_ASIO_NO_DEPRECATED
                                                                    BOOST_BEAST_USE_STD_STRING_VIEW)
  target_link_libraries(easel_server_integration_tests PRIVATE Boost::headers easel_test_postgres)
endif()
if(TARGET easel_server_unit_tests)
  target_compile_definitions(easel_server_unit_tests PRIVATE BOOST_ASIO_NO_DEPRECATED
                                                              BOOST_BEAST_USE_STD_STRING_VIEW)
  # The unit tests also cover internal pieces (event hub, framing checks, router).
  target_include_directories(easel_server_unit_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
  # job_store_test makes a database as stores before the fleet columns did (sqlite3 directly).
  target_link_libraries(easel_server_unit_tests PRIVATE Boost::headers easel_test_postgres
                                                        SQLite::SQLite3)
endif()
if(EASEL_BUILD_TESTS)
  # README.md's curl examples, run against a live `easel serve` (server/tests/readme_curl_examples.py).
  find_program(EASEL_CURL curl)
  if(EASEL_CURL)
    add_test(NAME integration.server.readme_curl_examples
             COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/tests/readme_curl_examples.py"
                     "$<TARGET_FILE:easel>" "${PROJECT_SOURCE_DIR}")
    set_tests_properties(integration.server.readme_curl_examples PROPERTIES LABELS integration
                         TIMEOUT 300)
  endif()
  # Two real `easel serve` on one data directory: the second refuses within 1 s, naming the first
  # (5 s under a sanitizer, whose binary alone takes ~0.5 s to start).
  set(second_server_bound 1)
  if(EASEL_SANITIZE)
    set(second_server_bound 5)
  endif()
  add_test(NAME integration.server.second_server_refused
           COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/tests/second_server_test.py"
                   "$<TARGET_FILE:easel>" ${second_server_bound})
  set_tests_properties(integration.server.second_server_refused PROPERTIES LABELS integration
                       TIMEOUT 120)
  # The ETA a client reads (GET /v1/jobs/{id}) against the time the job really took, from feedback
  # round 1 on: a real `easel serve` paints the sample with the simulated arm paced at 10 simulated
  # seconds per wall second (an arm's clock, ~100 s; unpaced the rounds after the first take ~3 s,
  # too short a horizon to judge). bench/eta-accuracy, issue #27: within 30 %. Not in a sanitizer
  # build: there the computing between and after the rounds (sensing, planning the repairs, the
  # recording) is ~5x slower while the arm's paced clock is not, which no job on a real build sees
  # (measured: 47 %, the last round's end 1.4 s late).
  if(NOT EASEL_SANITIZE)
    add_test(NAME integration.server.eta_accuracy
             COMMAND python3 "${PROJECT_SOURCE_DIR}/bench/eta-accuracy" "$<TARGET_FILE:easel>"
                     --arm "sim?playback_rate=10" --max-error 0.3)
    # Alone: it judges predicted against real wall time, and a test beside it on the 2 cores
    # (container.e2e's image builds, a CLI run) stretches the paint stage's last seconds after
    # the final stroke, which the ETA does not model (worst errors of 53-69 % seen that way, 64 %
    # at load average 5; within the bound when it ran beside the light tests).
    set_tests_properties(integration.server.eta_accuracy PROPERTIES LABELS integration
                         TIMEOUT 600 RUN_SERIAL TRUE)
  endif()
  # `easel serve --store`: bad and unreachable store URIs refused at start, and a real PostgreSQL
  # database holding a real server's jobs. The bound tells a refusal from a hang, not a fast one
  # from a slow one: the process start alone took 2.9 s on these 2 cores at load average 7.
  set(store_option_bound 10)
  if(EASEL_SANITIZE)
    set(store_option_bound 20)
  endif()
  add_test(NAME integration.server.store_option
           COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/tests/store_option_test.py"
                   "$<TARGET_FILE:easel>" "$<TARGET_FILE:easel-test-postgres>"
                   ${store_option_bound})
  set_tests_properties(integration.server.store_option PROPERTIES LABELS integration TIMEOUT 300)
  # A fleet: three real `easel serve` on one PostgreSQL run 30 jobs, each once; a node SIGKILLed
  # while painting has its job finished by another (docs/fleet.md). Five processes at once: not
  # under a sanitizer, where the release run's minute would be ten.
  if(NOT EASEL_SANITIZE)
    add_test(NAME integration.server.fleet
             COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/tests/fleet_test.py"
                     "$<TARGET_FILE:easel>" "$<TARGET_FILE:easel-test-postgres>" 30)
    set_tests_properties(integration.server.fleet PROPERTIES LABELS integration
                         SKIP_RETURN_CODE 77 TIMEOUT 900)
  endif()
  # A real `easel serve` killed with SIGKILL mid-job and restarted: no sequence number repeats.
  add_test(NAME integration.server.seq_after_sigkill
           COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/tests/seq_after_sigkill_test.py"
                   "$<TARGET_FILE:easel>" "${PROJECT_SOURCE_DIR}")
  set_tests_properties(integration.server.seq_after_sigkill PROPERTIES LABELS integration
                       SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
