# Matterport skyboxes on disk and MatterSim's 36 discretized views rendered from them on the CPU
# (docs/featurize.md): what featurize, the simulator and the mesh renderer share. OpenCV's core,
# imgproc and imgcodecs only; the network (OpenCV DNN) is featurize's.
add_library(navforge_views src/skybox.cpp)
target_include_directories(navforge_views PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(navforge_views SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(navforge_views PUBLIC navforge_formats navforge_sampler opencv_core opencv_imgproc opencv_imgcodecs)
navforge_library(navforge_views)
