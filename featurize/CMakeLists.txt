# The featurize stage: skybox -> 36 views (navforge_views) -> CNN (OpenCV DNN) -> feature store.

add_library(navforge_featurize
  src/backbone.cpp
  src/featurize.cpp
)
target_include_directories(navforge_featurize PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_featurize PUBLIC navforge_views navforge_features opencv_dnn)
navforge_library(navforge_featurize)

navforge_tool(featurize tools/featurize.cpp navforge_featurize navforge_dist)
