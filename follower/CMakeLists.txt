# The EnvDrop follower in libtorch: train-follower, run-follower (docs/follower.md).
add_library(navforge_follower src/follower.cpp src/training.cpp)
target_include_directories(navforge_follower PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_follower PUBLIC navforge_nav navforge_nn navforge_pretrain)
navforge_use_torch_pch(navforge_follower)
navforge_library(navforge_follower)

navforge_tool(train-follower tools/train_follower.cpp navforge_follower navforge_common TORCH)
navforge_tool(run-follower tools/run_follower.cpp navforge_follower navforge_common TORCH)
