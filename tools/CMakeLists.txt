# Developer tools that make the project's own data.
add_executable(easel_make_sample_scene make_sample_scene/main.cpp)
target_link_libraries(easel_make_sample_scene PRIVATE easel::sim CLI11::CLI11 easel_warnings easel_sanitizers)
set_target_properties(easel_make_sample_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
easel_use_pch(easel_make_sample_scene cli)
add_executable(easel_make_studio_assets make_studio_assets/main.cpp)
target_link_libraries(easel_make_studio_assets PRIVATE CLI11::CLI11 easel_warnings easel_sanitizers)
set_target_properties(easel_make_studio_assets PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
easel_use_pch(easel_make_studio_assets cli)
