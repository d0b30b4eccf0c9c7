# Benchmarks (Google Benchmark) and evaluation programs. Not run by CTest.
add_executable(easel_stereo_bench stereo_bench.cpp)
target_link_libraries(easel_stereo_bench PRIVATE easel::perception benchmark::benchmark easel_warnings)
