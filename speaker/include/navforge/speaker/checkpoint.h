#pragma once
// Speaker checkpoints (schema navforge.speaker, docs/formats.md) on nn/'s checkpoint helpers.
#include <cstdint>
#include <string>
#include <vector>

#include "navforge/nn/torch_io.h"
#include "navforge/sampler/geometry.h"
#include "navforge/speaker/speaker.h"

namespace navforge {

// A checkpoint is one safetensors file (schema navforge.speaker, docs/formats.md): the model's
// parameters as F32 tensors "model.<name>", Adam's moments "adam.<name>.exp_avg(_sq)" when saved
// for resuming, and metadata: config, vocabulary, iteration, best BLEU, seed, RNG state.
struct SpeakerCheckpoint {
  SpeakerConfig config;
  std::vector<std::string> vocab;
  int64_t iteration = 0;
  double best_bleu = -1;
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();  // training options and the like
};
// The agent model the checkpoint was trained with (extra "agent"; checkpoints from before the
// switch existed were trained with the continuous agent).
AgentModel speaker_checkpoint_agent(const SpeakerCheckpoint& info, const std::string& path);
void save_speaker(const std::string& path, Speaker& model, const SpeakerCheckpoint& info,
                     torch::optim::Adam* optimizer = nullptr);
// InputError naming the file (and the tensor) when it is not a speaker checkpoint or does not fit.
Speaker load_speaker(const std::string& path, SpeakerCheckpoint* info, torch::Device device = torch::kCPU);
// Adam's moments and the CPU RNG state of a checkpoint saved with its optimizer, into an
// optimizer built over `model`'s parameters.
void restore_speaker_training_state(const std::string& path, Speaker& model, torch::optim::Adam& optimizer);
SpeakerCheckpoint read_speaker_checkpoint(const std::string& path);

}  // namespace navforge
