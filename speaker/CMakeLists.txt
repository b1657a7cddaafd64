

# Metrics and the speaker's view of paths need no libtorch.
add_library(navforge_speaker_data
  src/speaker_data.cpp
  src/metrics.cpp
)
target_include_directories(navforge_speaker_data PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_speaker_data PUBLIC navforge_features navforge_sampler navforge_formats)
navforge_library(navforge_speaker_data)

add_library(navforge_speaker
  src/speaker.cpp      # the model
  src/corpus.cpp       # paths with encoded instructions, batches
  src/checkpoint.cpp   # checkpoints (nn/'s helpers)
  src/decoding.cpp     # argmax, sampling, beam search
  src/training.cpp     # train_speaker
)
target_include_directories(navforge_speaker PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(navforge_speaker SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
target_link_libraries(navforge_speaker PUBLIC navforge_speaker_data navforge_nn)
navforge_use_torch_pch(navforge_speaker)
navforge_library(navforge_speaker)

navforge_tool(train-speaker tools/train_speaker.cpp navforge_speaker navforge_dist TORCH)
navforge_tool(synth-instructions tools/synth_instructions.cpp navforge_speaker navforge_dist TORCH)
navforge_tool(eval-speaker tools/eval_speaker.cpp navforge_speaker navforge_dist)  # reads no model
