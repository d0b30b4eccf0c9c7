# Benchmarks (Google Benchmark) and evaluation programs. Not run by CTest.
add_executable(planning_bench planning_bench.cpp)
target_link_libraries(planning_bench PRIVATE easel::planning easel::peer_hertzmann benchmark::benchmark easel_warnings)
