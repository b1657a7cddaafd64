# navforge's own corpus formats, read: the triplet set, its instruction table, the pre-training
# shards and their reader, and the tokenizer rule the shards are written with. The stages that
# write them are pipeline/'s; the report, the follower and pretrain read through this library alone.
add_library(navforge_corpus src/triplet_set.cpp src/pretrain_reader.cpp)
target_include_directories(navforge_corpus PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_corpus PUBLIC navforge_features navforge_sampler navforge_formats)
navforge_library(navforge_corpus)
