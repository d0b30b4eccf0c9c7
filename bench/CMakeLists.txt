# Benchmarks (Google Benchmark) and evaluation programs. Not run by CTest.
add_executable(easel_stereo_bench stereo_bench.cpp)
target_link_libraries(easel_stereo_bench PRIVATE easel::perception benchmark::benchmark easel_warnings)
add_executable(planning_bench planning_bench.cpp)
target_link_libraries(planning_bench PRIVATE easel::planning easel::peer_hertzmann benchmark::benchmark easel_warnings)
# sim: IK per waypoint, physics + painting real-time factor, offscreen rendering fps.
foreach(sim_bench sim_ik sim_studio sim_render)
  add_executable(easel_${sim_bench}_bench ${sim_bench}_bench.cpp)
  target_link_libraries(easel_${sim_bench}_bench PRIVATE easel::sim benchmark::benchmark easel_warnings)
  target_compile_definitions(easel_${sim_bench}_bench PRIVATE EASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# Server on loopback: wrk against GET /v1/jobs/{id}, WebSocket fan-out (docs/server.md).
add_executable(easel_server_bench server_bench.cpp)
target_link_libraries(easel_server_bench PRIVATE easel::server Boost::headers easel_warnings)
target_compile_definitions(easel_server_bench PRIVATE BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)
set_source_files_properties(server_bench.cpp PROPERTIES COMPILE_OPTIONS
                            "-Wno-null-dereference;-Wno-restrict")
# CIFS next to GrabCut on the same GrabCut-set images and band trimaps (docs/perception-cifs.md).
add_executable(easel_segmentation_bench segmentation_bench.cpp)
target_link_libraries(easel_segmentation_bench PRIVATE easel::perception easel::segmentation_peers
                                                       easel_segment_eval benchmark::benchmark
                                                       easel_warnings)
target_compile_definitions(easel_segmentation_bench PRIVATE EASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# sub-MDC+K (colour cells and per pixel) next to Wu and libimagequant on Kodak crops
# (docs/perception-colour.md).
add_executable(easel_colour_bench colour_bench.cpp)
target_link_libraries(easel_colour_bench PRIVATE easel::perception easel::colour_peers
                                                 benchmark::benchmark easel_warnings)
target_compile_definitions(easel_colour_bench PRIVATE EASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The job a user runs (run_job ingest ... plan on the bundled sample), split per stage into
# computing and file work (docs/performance.md).
add_executable(easel_job_bench job_bench.cpp)
target_link_libraries(easel_job_bench PRIVATE easel::pipeline benchmark::benchmark easel_warnings)
target_compile_definitions(easel_job_bench PRIVATE EASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Precompiled headers (cmake/EaselPrecompiledHeaders.cmake).
foreach(bench easel_stereo_bench planning_bench easel_sim_ik_bench easel_sim_studio_bench
              easel_sim_render_bench easel_segmentation_bench easel_colour_bench easel_job_bench)
  easel_use_pch(${bench} core)
endforeach()
easel_use_pch(easel_server_bench server)
