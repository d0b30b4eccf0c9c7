# One target per parser of untrusted input (see docs/reliability.md), built two ways from the same
# fuzz/<name>_fuzz.cpp:
#  * `fuzz` preset (clang, EASEL_BUILD_FUZZERS=ON): libFuzzer executables bin/<name>_fuzz for long,
#    coverage-guided runs (scripts/run-fuzzers, bench/fuzz-all). Every library is instrumented with
#    -fsanitize=fuzzer-no-link,address,undefined (EASEL_SANITIZE).
#  * every build with tests (GCC release and asan-ubsan): bin/<name>_fuzz_replay, the same
#    LLVMFuzzerTestOneInput under fuzz/replay_main.cpp, registered as the CTest test
#    fuzz-smoke.<name> (label fuzz-smoke): the committed corpus, then a fixed, seeded number of
#    deterministic mutants. CI gets the corpus regressions and a short smoke run without a second
#    compiler build.
if(EASEL_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "EASEL_BUILD_FUZZERS needs clang (libFuzzer): use `cmake --preset fuzz`")
endif()

if(EASEL_BUILD_FUZZERS)
  add_custom_target(easel_fuzzers)
else()
  add_custom_target(easel_fuzz_replays)
endif()

# The replay's sanitizer options: those of the asan-ubsan test preset, plus an allocation cap like
# libFuzzer's -rss_limit_mb (a parser asking for gigabytes is a finding, not an OOM of the runner).
set(EASEL_FUZZ_REPLAY_ASAN_OPTIONS
    "detect_leaks=1:abort_on_error=1:strict_string_checks=1:max_allocation_size_mb=2048:allocator_may_return_null=0")

# easel_add_fuzzer(<name> MUTATIONS <n> [SOURCES <files>...] [LIBS <targets>...]
#                  [INCLUDES <dirs>...] [DEFINES <defs>...])
# MUTATIONS is the smoke test's mutant count, chosen so that it takes a few seconds under
# asan-ubsan on the 2-core CI machine (the targets differ by 100× in speed). The small
# self-contained parsers are compiled in directly through SOURCES so their targets do not wait for
# (or depend on) the whole library tree.
function(easel_add_fuzzer name)
  cmake_parse_arguments(F "" "MUTATIONS" "SOURCES;LIBS;INCLUDES;DEFINES" ${ARGN})
  if(EASEL_BUILD_FUZZERS)
    set(exe ${name}_fuzz)
    add_executable(${exe} ${name}_fuzz.cpp ${F_SOURCES})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    add_dependencies(easel_fuzzers ${exe})
  else()
    set(exe ${name}_fuzz_replay)
    add_executable(${exe} ${name}_fuzz.cpp replay_main.cpp ${F_SOURCES})
    add_dependencies(easel_fuzz_replays ${exe})
    add_test(NAME fuzz-smoke.${name}
             COMMAND ${exe} "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}" --mutations ${F_MUTATIONS}
                     --seed 12 --artifact-prefix "${CMAKE_CURRENT_BINARY_DIR}/${name}-")
    set_tests_properties(fuzz-smoke.${name} PROPERTIES LABELS fuzz-smoke TIMEOUT 120
                         ENVIRONMENT "ASAN_OPTIONS=${EASEL_FUZZ_REPLAY_ASAN_OPTIONS}")
  endif()
  target_link_libraries(${exe} PRIVATE ${F_LIBS} easel_warnings easel_sanitizers)
  target_include_directories(${exe} PRIVATE ${F_INCLUDES})
  target_compile_definitions(${exe} PRIVATE ${F_DEFINES})
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
endfunction()

set(server_inc "${PROJECT_SOURCE_DIR}/server/include")
easel_add_fuzzer(multipart MUTATIONS 10000 SOURCES ../server/src/multipart.cpp INCLUDES ${server_inc})
easel_add_fuzzer(image_header MUTATIONS 10000 SOURCES ../pipeline/src/image_header.cpp
                 INCLUDES "${PROJECT_SOURCE_DIR}/pipeline/include")
easel_add_fuzzer(rtde MUTATIONS 10000 SOURCES ../robot/src/rtde.cpp
                 INCLUDES "${PROJECT_SOURCE_DIR}/robot/include")
easel_add_fuzzer(protocol MUTATIONS 10000 LIBS easel::protocol)
easel_add_fuzzer(trajectory MUTATIONS 5000 LIBS easel::planning)
easel_add_fuzzer(strokes MUTATIONS 5000 LIBS easel::planning)
easel_add_fuzzer(calibration MUTATIONS 3000 LIBS easel::perception)
easel_add_fuzzer(scene MUTATIONS 1000 LIBS easel::sim)
easel_add_fuzzer(urdf MUTATIONS 1000 LIBS easel::sim)
easel_add_fuzzer(params MUTATIONS 3000 LIBS easel::pipeline)
# The HTTP target drives the server's internal pieces (router, job manager, event hub) directly.
easel_add_fuzzer(http MUTATIONS 2000 LIBS easel::server Boost::headers SQLite::SQLite3
                 INCLUDES "${PROJECT_SOURCE_DIR}/server/src"
                 DEFINES BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Same GCC 12 false positives inside Asio/Beast as the server's own sources (server/CMakeLists.txt).
  set_source_files_properties(http_fuzz.cpp PROPERTIES COMPILE_OPTIONS
                              "-Wno-null-dereference;-Wno-restrict")
  easel_use_pch(http_fuzz_replay server)
endif()
