add_library(navforge_pipeline
  src/triplets.cpp
  src/pretrain.cpp
  src/exporters.cpp
)
target_include_directories(navforge_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navforge_pipeline PUBLIC navforge_features navforge_sampler navforge_formats)

foreach(tool make-triplets pretrain-shards pretrain-batches export-pretrain)
  string(REPLACE "-" "_" source ${tool})
  add_executable(${tool} tools/${source}.cpp)
  target_link_libraries(${tool} PRIVATE navforge_pipeline navforge_dist)
endforeach()
