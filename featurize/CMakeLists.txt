# The featurize stage: skybox -> 36 views (navforge_views) -> CNN (libtorch or OpenCV DNN) -> feature store.

add_library(navforge_featurize
  src/backbone.cpp
  src/torch_resnet.cpp  # torchvision's ResNets on libtorch
  src/featurize.cpp
  src/train_backbone.cpp  # train-backbone: a ResNet trained on the synthetic world's views
)
target_include_directories(navforge_featurize PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_featurize PUBLIC navforge_views navforge_features opencv_dnn PRIVATE navforge_nn navforge_world)
navforge_use_torch_pch(navforge_featurize)
set_source_files_properties(src/featurize.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)  # no libtorch there
navforge_library(navforge_featurize)

navforge_tool(featurize tools/featurize.cpp navforge_featurize navforge_dist)
navforge_tool(train-backbone tools/train_backbone.cpp navforge_featurize navforge_common)
navforge_tool(probe-features tools/probe_features.cpp navforge_featurize navforge_common)
navforge_tool(label-features tools/label_features.cpp navforge_featurize navforge_common)
