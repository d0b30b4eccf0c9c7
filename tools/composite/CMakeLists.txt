# Test-data tools: the stereo composite generator (an object pasted in front of an empty-scene pair,
# with its ground-truth mask) as a library, and the program that writes composites to a folder.
easel_add_module(composite DEPENDS easel::perception ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
add_executable(easel_make_composites app/make_composites.cpp)
target_link_libraries(easel_make_composites PRIVATE easel::composite CLI11::CLI11 easel_warnings
                                                    easel_sanitizers)
set_target_properties(easel_make_composites PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
easel_use_pch(easel_make_composites cli)
