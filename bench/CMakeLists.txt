# Benchmarks (Google Benchmark) and evaluation programs. Not run by CTest.
add_executable(easel_stereo_bench stereo_bench.cpp)
target_link_libraries(easel_stereo_bench PRIVATE easel::perception benchmark::benchmark easel_warnings)
add_executable(planning_bench planning_bench.cpp)
target_link_libraries(planning_bench PRIVATE easel::planning easel::peer_hertzmann benchmark::benchmark easel_warnings)
