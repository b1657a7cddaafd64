add_library(navforge_featurize
  src/orientation.cpp
  src/feature_store.cpp
  src/r2r_tsv.cpp
)
target_include_directories(navforge_featurize PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navforge_featurize PUBLIC navforge_formats navforge_sampler)

add_executable(feature-store tools/feature_store.cpp)
target_link_libraries(feature-store PRIVATE navforge_featurize)
