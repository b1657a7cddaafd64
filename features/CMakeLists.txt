# The feature store and the formats it is imported from and exported to (docs/formats.md): the
# light layer every model stage reads features through. No OpenCV here.
add_library(navforge_features
  src/feature_store.cpp
  src/orientation.cpp
  src/r2r_tsv.cpp
)
target_include_directories(navforge_features PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_features PUBLIC navforge_formats navforge_sampler)
navforge_library(navforge_features)

# HAMT/DUET's HDF5 feature files: a library of its own so that only the tools that read or write
# HDF5 (feature-store, the tests) link libhdf5, not every stage that reads a feature store.
add_library(navforge_features_hdf5 src/hdf5_features.cpp)
target_include_directories(navforge_features_hdf5 SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(navforge_features_hdf5 PUBLIC navforge_features PRIVATE ${HDF5_C_LIBRARIES})
navforge_library(navforge_features_hdf5)

navforge_tool(feature-store tools/feature_store.cpp navforge_features navforge_features_hdf5 navforge_common)
