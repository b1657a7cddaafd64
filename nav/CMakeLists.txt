# Navigation: R2R's metrics and eval-nav (the follower and its environment build on this).
add_library(navforge_nav src/metrics.cpp)
target_include_directories(navforge_nav PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navforge_nav PUBLIC navforge_sampler)

add_executable(eval-nav tools/eval_nav.cpp)
target_link_libraries(eval-nav PRIVATE navforge_nav)
