# Navigation: the environment, R2R's metrics and eval-nav (the follower builds on them).
add_library(navforge_nav src/metrics.cpp src/env.cpp)
target_include_directories(navforge_nav PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_nav PUBLIC navforge_sampler navforge_features)
navforge_library(navforge_nav)

navforge_tool(eval-nav tools/eval_nav.cpp navforge_nav navforge_common)
