add_library(navforge_pretrain
  src/model.cpp
  src/training.cpp
)
target_include_directories(navforge_pretrain PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navforge_pretrain PUBLIC navforge_pipeline navforge_nn)
navforge_use_torch_pch(navforge_pretrain)

foreach(tool pretrain encode)
  add_executable(${tool} tools/${tool}.cpp)
  target_link_libraries(${tool} PRIVATE navforge_pretrain navforge_common)
  navforge_use_torch_pch(${tool})
endforeach()
