

# Metrics and the speaker's view of paths need no libtorch.
add_library(navforge_speaker_data
  src/speaker_data.cpp
  src/metrics.cpp
)
target_include_directories(navforge_speaker_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navforge_speaker_data PUBLIC navforge_features navforge_sampler navforge_formats)

add_library(navforge_speaker
  src/speaker.cpp      # the model
  src/corpus.cpp       # paths with encoded instructions, batches
  src/checkpoint.cpp   # checkpoints (nn/'s helpers)
  src/decoding.cpp     # argmax, sampling, beam search
  src/training.cpp     # train_speaker
)
target_include_directories(navforge_speaker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(navforge_speaker SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
target_link_libraries(navforge_speaker PUBLIC navforge_speaker_data navforge_nn)
navforge_use_torch_pch(navforge_speaker)

foreach(tool train-speaker synth-instructions eval-speaker)
  string(REPLACE "-" "_" src ${tool})
  add_executable(${tool} tools/${src}.cpp)
  target_link_libraries(${tool} PRIVATE navforge_speaker navforge_dist)
  if(NOT tool STREQUAL eval-speaker)  # eval-speaker reads no model
    navforge_use_torch_pch(${tool})
  endif()
endforeach()
