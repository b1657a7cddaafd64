# libtorch helpers every model stage shares (threads, devices, checkpoint tensors, dropout, inference-time ops).
add_library(navforge_nn src/torch_io.cpp src/dropout.cpp src/inference_ops.cpp src/resnet.cpp src/training_loop.cpp)
target_include_directories(navforge_nn PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(navforge_nn SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
target_link_libraries(navforge_nn PUBLIC navforge_formats ${TORCH_LIBRARIES})
target_precompile_headers(navforge_nn PRIVATE <torch/torch.h>)
navforge_library(navforge_nn)
