# Benchmarks (Google Benchmark) and evaluation programs. Not run by CTest.
# Server on loopback: wrk against GET /v1/jobs/{id}, WebSocket fan-out (docs/server.md).
add_executable(easel_server_bench server_bench.cpp)
target_link_libraries(easel_server_bench PRIVATE easel::server Boost::headers easel_warnings)
target_compile_definitions(easel_server_bench PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)
set_source_files_properties(server_bench.cpp PROPERTIES COMPILE_OPTIONS
                            "-Wno-null-dereference;-Wno-restrict")
