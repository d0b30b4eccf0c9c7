# Peers the segmentation evaluation (`easel eval segment`) compares CIFS with: OpenCV's GrabCut and
# OpenCV contrib's information-flow matting. Contrib is linked here only, so the product libraries stay
# free of it.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc alphamat)
add_library(easel_segmentation_peers src/grabcut_peer.cpp src/alphamat_peer.cpp)
add_library(easel::segmentation_peers ALIAS easel_segmentation_peers)
target_include_directories(easel_segmentation_peers PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(easel_segmentation_peers PUBLIC opencv_core opencv_imgproc
                                               PRIVATE opencv_alphamat easel_warnings easel_sanitizers)
