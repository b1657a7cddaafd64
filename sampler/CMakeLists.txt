add_library(navforge_sampler
  src/house_graph.cpp
  src/geometry.cpp
  src/sampling.cpp
)
target_include_directories(navforge_sampler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navforge_sampler PUBLIC navforge_formats Eigen3::Eigen)

add_executable(sample-paths tools/sample_paths.cpp)
target_link_libraries(sample-paths PRIVATE navforge_sampler navforge_dist)

add_executable(export-candviews tools/export_candviews.cpp)
target_link_libraries(export-candviews PRIVATE navforge_sampler navforge_common)
