add_library(navforge_sampler
  src/house_graph.cpp
  src/geometry.cpp
  src/sampling.cpp
)
target_include_directories(navforge_sampler PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_sampler PUBLIC navforge_formats Eigen3::Eigen)
navforge_library(navforge_sampler)

navforge_tool(sample-paths tools/sample_paths.cpp navforge_sampler navforge_dist)
navforge_tool(export-candviews tools/export_candviews.cpp navforge_sampler navforge_common)
