add_library(navforge_pretrain
  src/model.cpp
  src/training.cpp
)
target_include_directories(navforge_pretrain PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_pretrain PUBLIC navforge_corpus navforge_nn)
navforge_use_torch_pch(navforge_pretrain)
navforge_library(navforge_pretrain)

foreach(tool pretrain encode)
  navforge_tool(${tool} tools/${tool}.cpp navforge_pretrain navforge_common TORCH)
endforeach()
