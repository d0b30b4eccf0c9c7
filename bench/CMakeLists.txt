# Benchmarks (Google Benchmark) and evaluation programs. Not run by CTest.
# sim: IK per waypoint, physics + painting real-time factor.
foreach(sim_bench sim_ik sim_studio)
  add_executable(easel_${sim_bench}_bench ${sim_bench}_bench.cpp)
  target_link_libraries(easel_${sim_bench}_bench PRIVATE easel::sim benchmark::benchmark easel_warnings)
  target_compile_definitions(easel_${sim_bench}_bench PRIVATE EASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
