find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(HDF5 REQUIRED COMPONENTS C)

add_library(navforge_featurize
  src/orientation.cpp
  src/feature_store.cpp
  src/r2r_tsv.cpp
  src/skybox.cpp
  src/backbone.cpp
  src/featurize.cpp
  src/hdf5_features.cpp
)
target_include_directories(navforge_featurize PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(navforge_featurize SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_include_directories(navforge_featurize SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(navforge_featurize PUBLIC navforge_formats navforge_sampler ${OpenCV_LIBS} PRIVATE ${HDF5_C_LIBRARIES})

add_executable(feature-store tools/feature_store.cpp)
target_link_libraries(feature-store PRIVATE navforge_featurize navforge_common)

add_executable(featurize tools/featurize.cpp)
target_link_libraries(featurize PRIVATE navforge_featurize navforge_dist)
