# Shared build settings for Easel's modules.
#
# easel_add_module(<name> [DEPENDS <targets>...] [PRIVATE_DEPENDS <targets>...] [PCH <set>])
#   Builds library easel_<name> (alias easel::<name>) from <module>/src/**/*.cpp with public headers in
#   <module>/include/easel/<name>/. Test sources in <module>/tests/unit/*.cpp and
#   <module>/tests/integration/*.cpp become the executables easel_<name>_unit_tests and
#   easel_<name>_integration_tests, registered with CTest under the labels "unit" and "integration".
#   The library compiles with the precompiled header set <set> (default core), its tests with
#   <set>_tests when that set exists, else tests (cmake/EaselPrecompiledHeaders.cmake).

add_library(easel_warnings INTERFACE)
target_compile_options(easel_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wnon-virtual-dtor -Woverloaded-virtual -Wimplicit-fallthrough
  -Wmisleading-indentation -Wnull-dereference -Wformat=2
  $<$<BOOL:${EASEL_WERROR}>:-Werror>)
if(EASEL_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Sanitizer instrumentation makes GCC 12 report -Wmaybe-uninitialized and -Wnull-dereference inside
  # libstdc++, CLI11 and Boost (std::regex, CLI::detail::split, beast::http::basic_parser) where release
  # builds see nothing; release keeps both checks, so our own code is still held to them.
  target_compile_options(easel_warnings INTERFACE -Wno-maybe-uninitialized -Wno-null-dereference
                                                  -Wno-restrict)
endif()

# GCC 12 under -fsanitize=thread warns (-Wtsan) at every std::atomic_thread_fence, which Asio's
# handler completion (std_fenced_block) uses: TSan does not model fences. Asio's handoffs also
# go through its scheduler's mutex, which TSan does see, so a race through a fence alone would
# still be reported as one. Only the files that instantiate Asio add this (robot, server).
set(EASEL_ASIO_TSAN_OPTIONS "")
if(EASEL_SANITIZE MATCHES "thread" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(EASEL_ASIO_TSAN_OPTIONS "-Wno-tsan")
endif()

add_library(easel_sanitizers INTERFACE)
if(EASEL_SANITIZE)
  target_compile_options(easel_sanitizers INTERFACE -fsanitize=${EASEL_SANITIZE} -fno-omit-frame-pointer
                                                    -fno-sanitize-recover=all)
  target_link_options(easel_sanitizers INTERFACE -fsanitize=${EASEL_SANITIZE})
endif()

# Under a sanitizer, glue code compiles at -O0: the test executables' own sources and the
# command-line front ends (the `easel` binary's commands, the tools), whose speed no test measures.
# The code under test (the libraries) keeps the preset's optimisation; gtest/Beast/CLI11/json-heavy
# glue files compile in about half the time (docs/development.md). Their precompiled header sets
# (tests, server_tests, cli) get the same flag, as GCC requires.
set(EASEL_GLUE_COMPILE_OPTIONS "")
if(EASEL_SANITIZE)
  set(EASEL_GLUE_COMPILE_OPTIONS -O0)
endif()

# Where tests and benchmarks look for the evaluation data (they skip with a message when it is absent).
set(EASEL_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Evaluation data folder (tests, benchmarks)")

# Tests are named <label>.<module>.<Suite>.<Test> (e.g. unit.server.RouterTest.Healthz), so a
# label and a module select with one regex: ctest -R '^integration\.server\.'.
function(easel_add_test_executable target label module)
  cmake_parse_arguments(T "" "PCH" "SOURCES;LIBS" ${ARGN})
  add_executable(${target} ${T_SOURCES})
  target_link_libraries(${target} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main
                                          easel_warnings easel_sanitizers easel_test_support)
  if(NOT T_PCH)
    set(T_PCH tests)
  endif()
  # The server's tests drive Beast WebSocket clients whose speed its timing tests depend on (a
  # stalled client at -O0 under ASan drained too slowly to see its close frame): they keep -O1.
  if(NOT T_PCH STREQUAL "server_tests")
    target_compile_options(${target} PRIVATE ${EASEL_GLUE_COMPILE_OPTIONS})
  endif()
  easel_use_pch(${target} ${T_PCH})
  # A module may give its tests an environment: set EASEL_TEST_ENVIRONMENT ("NAME=value" items)
  # before easel_add_module (the server's integration tests get their protocol checker so).
  set(environment)
  if(EASEL_TEST_ENVIRONMENT)
    set(environment ENVIRONMENT "${EASEL_TEST_ENVIRONMENT}")
  endif()
  gtest_discover_tests(${target} PROPERTIES LABELS ${label} ${environment} DISCOVERY_TIMEOUT 60
                       TEST_PREFIX "${label}.${module}.")
endfunction()

function(easel_add_module name)
  cmake_parse_arguments(M "" "PCH" "DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  if(NOT M_PCH)
    set(M_PCH core)
  endif()
  set(test_pch tests)
  if(TARGET easel_pch_${M_PCH}_tests)
    set(test_pch ${M_PCH}_tests)
  endif()
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
  if(srcs)
    add_library(easel_${name} ${srcs})
    target_include_directories(easel_${name} PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
                                             PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
    target_link_libraries(easel_${name} PUBLIC ${M_DEPENDS} easel_sanitizers
                                        PRIVATE ${M_PRIVATE_DEPENDS} easel_warnings)
    easel_use_pch(easel_${name} ${M_PCH})
  else()
    add_library(easel_${name} INTERFACE)
    target_include_directories(easel_${name} INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/include")
    target_link_libraries(easel_${name} INTERFACE ${M_DEPENDS})
  endif()
  add_library(easel::${name} ALIAS easel_${name})

  if(EASEL_BUILD_TESTS)
    foreach(label unit integration)
      file(GLOB test_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/${label}/*.cpp")
      if(test_srcs)
        easel_add_test_executable(easel_${name}_${label}_tests ${label} ${name}
                                  SOURCES ${test_srcs} LIBS easel::${name} ${M_PRIVATE_DEPENDS}
                                  PCH ${test_pch})
      endif()
    endforeach()
  endif()
endfunction()
