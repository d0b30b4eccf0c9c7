file(GLOB cli_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_executable(easel ${cli_srcs})
target_link_libraries(easel PRIVATE easel::pipeline easel::server easel::peer_hertzmann easel::segmentation_peers
                                    CLI11::CLI11 easel_warnings easel_sanitizers)
# The CLI binary sits at the top of the build tree so scripts and tests find it in one place.
set_target_properties(easel PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
