add_executable(make-grid-world grid_world.cpp)
target_link_libraries(make-grid-world PRIVATE navforge_views navforge_common)

add_executable(make-grid-instructions grid_instructions.cpp)
target_link_libraries(make-grid-instructions PRIVATE navforge_sampler navforge_common)
