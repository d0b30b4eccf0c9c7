# Hertzmann (1998) painterly rendering, the stroke-planning baseline of `easel eval paint`. A peer, not a
# product feature: only evaluation programs link it.
add_library(easel_peer_hertzmann src/hertzmann.cpp)
add_library(easel::peer_hertzmann ALIAS easel_peer_hertzmann)
target_include_directories(easel_peer_hertzmann PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(easel_peer_hertzmann PUBLIC easel::planning ${OpenCV_LIBS} easel_sanitizers
                                           PRIVATE easel_warnings)
