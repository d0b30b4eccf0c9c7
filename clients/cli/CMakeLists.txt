# What `easel` and `easel-eval` (eval/) share: the number validators of commands.hpp and the job
# inputs that are not the user's images (a bundled sample, a rendered object scene).
add_library(easel_cli_common STATIC src/scene_inputs.cpp)
target_include_directories(easel_cli_common PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(easel_cli_common PUBLIC easel::pipeline easel::sim CLI11::CLI11
                                       PRIVATE easel_warnings easel_sanitizers)
easel_use_pch(easel_cli_common core)
file(GLOB cli_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
list(FILTER cli_srcs EXCLUDE REGEX "scene_inputs\\.cpp$")
add_executable(easel ${cli_srcs})
target_link_libraries(easel PRIVATE easel::pipeline easel::server easel_cli_common CLI11::CLI11
                                    easel_warnings easel_sanitizers)
# The CLI binary sits at the top of the build tree so scripts and tests find it in one place.
set_target_properties(easel PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
easel_use_pch(easel cli)
# The client commands (submit, watch, get, cancel, pause, resume) speak HTTP/WebSocket with Beast;
# GCC 12 at -O3 warns falsely inside Asio there (-Wnull-dereference), as in server/CMakeLists.txt.
target_link_libraries(easel PRIVATE Boost::headers)
set_source_files_properties(src/api_client.cpp PROPERTIES
  COMPILE_DEFINITIONS "BOOST_ASIO_NO_DEPRECATED;BOOST_BEAST_USE_STD_STRING_VIEW"
  COMPILE_OPTIONS "-Wno-null-dereference;-Wno-restrict")
if(EASEL_BUILD_TESTS)
  add_test(NAME integration.cli.client_commands
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/tests/client_commands_test.sh" "$<TARGET_FILE:easel>"
                   "${PROJECT_SOURCE_DIR}")
  set_tests_properties(integration.cli.client_commands PROPERTIES LABELS integration TIMEOUT 300)
endif()
