# Peers the evaluation programs compare against (small libraries easel-eval and the benchmarks link):
# colour quantisers here, Hertzmann's painterly renderer and the segmentation peers in their folders.
add_subdirectory(hertzmann)
add_subdirectory(segmentation)

find_package(PkgConfig REQUIRED)
pkg_check_modules(IMAGEQUANT REQUIRED IMPORTED_TARGET imagequant)
# libimagequant runs OpenMP loops; the peer pins them to one thread (omp_set_num_threads) where the
# compiler is gcc with OpenMP (libimagequant links libgomp; the clang fuzz build runs no evaluation).
find_package(OpenMP COMPONENTS CXX)

file(GLOB peer_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(easel_colour_peers STATIC ${peer_srcs})
add_library(easel::colour_peers ALIAS easel_colour_peers)
target_include_directories(easel_colour_peers PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(easel_colour_peers PUBLIC easel::perception ${OpenCV_LIBS}
                                        PRIVATE PkgConfig::IMAGEQUANT easel_warnings)
if(OpenMP_CXX_FOUND AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_link_libraries(easel_colour_peers PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(easel_colour_peers PRIVATE EASEL_PEERS_OPENMP=1)
endif()
