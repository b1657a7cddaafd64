add_executable(make-grid-world grid_world.cpp)
target_link_libraries(make-grid-world PRIVATE navforge_featurize)
