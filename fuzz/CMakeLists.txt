# libFuzzer targets, one per parser of untrusted input (see docs/reliability.md). Built by the `fuzz`
# preset only: clang instruments the libraries with -fsanitize=fuzzer-no-link,address,undefined
# (EASEL_SANITIZE) and links these executables with the libFuzzer driver.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "EASEL_BUILD_FUZZERS needs clang (libFuzzer): use `cmake --preset fuzz`")
endif()

add_custom_target(easel_fuzzers)

# easel_add_fuzzer(<name> [SOURCES <files>...] [LIBS <targets>...]) builds fuzz/<name>_fuzz.cpp
# (plus SOURCES) into bin/<name>_fuzz. The small self-contained parsers are compiled in directly
# through SOURCES so their targets do not wait for (or depend on) the whole library tree.
function(easel_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name}_fuzz ${name}_fuzz.cpp ${F_SOURCES})
  target_link_libraries(${name}_fuzz PRIVATE ${F_LIBS} easel_warnings easel_sanitizers)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name}_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
  add_dependencies(easel_fuzzers ${name}_fuzz)
endfunction()

easel_add_fuzzer(multipart SOURCES ../server/src/multipart.cpp)
easel_add_fuzzer(image_header SOURCES ../server/src/image_header.cpp)
easel_add_fuzzer(rtde SOURCES ../robot/src/rtde.cpp)
foreach(t multipart_fuzz image_header_fuzz)
  target_include_directories(${t} PRIVATE "${PROJECT_SOURCE_DIR}/server/include")
endforeach()
target_include_directories(rtde_fuzz PRIVATE "${PROJECT_SOURCE_DIR}/robot/include")
easel_add_fuzzer(protocol LIBS easel::protocol)
easel_add_fuzzer(trajectory LIBS easel::planning)
easel_add_fuzzer(strokes LIBS easel::planning)
easel_add_fuzzer(calibration LIBS easel::perception)
easel_add_fuzzer(scene LIBS easel::sim)
easel_add_fuzzer(urdf LIBS easel::sim)
easel_add_fuzzer(params LIBS easel::pipeline)
easel_add_fuzzer(http LIBS easel::server Boost::headers SQLite::SQLite3)
# The HTTP target drives the server's internal pieces (router, job manager, event hub) directly.
target_include_directories(http_fuzz PRIVATE "${PROJECT_SOURCE_DIR}/server/src")
target_compile_definitions(http_fuzz PRIVATE BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)
