add_library(navforge_pipeline
  src/triplets.cpp
  src/pretrain.cpp
  src/exporters.cpp
  src/export_prevalent.cpp
  src/export_enc.cpp
  src/export_duet.cpp
  src/export_hamt.cpp
)
target_include_directories(navforge_pipeline PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_pipeline PUBLIC navforge_corpus navforge_features navforge_sampler navforge_formats)
navforge_library(navforge_pipeline)

foreach(tool make-triplets pretrain-shards pretrain-batches export-pretrain)
  string(REPLACE "-" "_" source ${tool})
  navforge_tool(${tool} tools/${source}.cpp navforge_pipeline navforge_dist)
endforeach()
