#include "navforge/speaker/checkpoint.h"

#include <cstdio>

#include "navforge/formats/error.h"
#include "navforge/formats/shard.h"
#include "navforge/sampler/geometry.h"

namespace navforge {

namespace {
const char* kSchema = "navforge.speaker";
constexpr int kSchemaVersion = 2;  // 2: adam_steps as integers (1: decimal strings; still read)

}  // namespace

AgentModel speaker_checkpoint_agent(const SpeakerCheckpoint& info, const std::string& path) {
  AgentModel m = AgentModel::kContinuous;
  if (info.extra.contains("agent") &&
      !(info.extra["agent"].is_string() && agent_model_from_name(info.extra["agent"].get<std::string>(), &m)))
    throw InputError(path, "extra.agent", "not an agent model (discretized or continuous)");
  return m;
}

void save_speaker(const std::string& path, Speaker& model, const SpeakerCheckpoint& info, torch::optim::Adam* opt) {
  ShardWriter w;
  add_parameters(w, *model);
  if (opt) add_optimizer_state(w, *model, *opt);
  set_checkpoint_header(w, kSchema, kSchemaVersion, {info.config.to_json(), info.vocab, info.iteration, info.extra});
  char best[64];
  std::snprintf(best, sizeof best, "%.17g", info.best_bleu);
  w.set_metadata("best_bleu", best);
  w.write(path);
}

SpeakerCheckpoint read_speaker_checkpoint(const std::string& path) {
  ShardReader r(path);
  const CheckpointHeader h = read_checkpoint_header(r, kSchema, 1, kSchemaVersion, "speaker");
  SpeakerCheckpoint info;
  try {
    info.config = SpeakerConfig::from_json(h.config);
    info.best_bleu = std::stod(r.metadata("best_bleu"));
  } catch (const std::exception& e) {
    throw InputError(path, "metadata", std::string("checkpoint description is damaged: ") + e.what());
  }
  info.vocab = h.vocab;
  info.iteration = h.iteration;
  info.extra = h.extra;
  if (int(info.vocab.size()) != info.config.vocab) throw InputError(path, "vocab", "vocabulary size disagrees with the config");
  return info;
}

Speaker load_speaker(const std::string& path, SpeakerCheckpoint* info, torch::Device device) {
  *info = read_speaker_checkpoint(path);
  ShardReader r(path);
  Speaker model(info->config);
  copy_parameters(r, *model);
  model->to(device);
  return model;
}

void restore_speaker_training_state(const std::string& path, Speaker& model, torch::optim::Adam& optimizer) {
  restore_optimizer_state(ShardReader(path), *model, optimizer);
}

}  // namespace navforge
