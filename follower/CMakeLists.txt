# The EnvDrop follower in libtorch: train-follower, run-follower (docs/follower.md).
add_library(navforge_follower src/follower.cpp src/training.cpp)
target_include_directories(navforge_follower PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navforge_follower PUBLIC navforge_nav navforge_nn navforge_pretrain)
navforge_use_torch_pch(navforge_follower)

add_executable(train-follower tools/train_follower.cpp)
target_link_libraries(train-follower PRIVATE navforge_follower navforge_common)
navforge_use_torch_pch(train-follower)
add_executable(run-follower tools/run_follower.cpp)
target_link_libraries(run-follower PRIVATE navforge_follower navforge_common)
navforge_use_torch_pch(run-follower)
