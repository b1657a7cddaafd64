#pragma once
// Training, checkpoints and decoding of the speaker (docs/speaker.md).
#include <cstdint>
#include <string>
#include <vector>

#include "navforge/formats/tokenizer.h"
#include "navforge/nn/torch_io.h"
#include "navforge/speaker/metrics.h"
#include "navforge/speaker/speaker.h"
#include "navforge/speaker/speaker_data.h"

namespace navforge {

// Paths with their encoded instructions, as training and evaluation use them.
struct SpeakerCorpus {
  std::string file;
  std::vector<R2RPath> records;
  std::vector<SpeakerPath> paths;
  std::vector<std::vector<std::vector<int32_t>>> encoded;  // per path, per instruction: BOS .. EOS
  std::vector<std::vector<Tokens>> references;             // per path: the tokenized instructions
};
SpeakerCorpus load_corpus(const SpeakerWorld& world, const std::string& file, const R2RVocab& vocab,
                          bool need_instructions, size_t max_length = 80);

// Batched model inputs for some paths of a corpus.
struct SpeakerBatch {
  torch::Tensor actions, views, lengths;
};
SpeakerBatch make_batch(const SpeakerWorld& world, const std::vector<const SpeakerPath*>& paths, torch::Device device);

// A checkpoint is one safetensors file (schema navforge.speaker, docs/formats.md): the model's
// parameters as F32 tensors "model.<name>", Adam's moments "adam.<name>.exp_avg(_sq)" when saved
// for resuming, and metadata: config, vocabulary, iteration, best BLEU, seed, RNG state.
struct CheckpointInfo {
  SpeakerConfig config;
  std::vector<std::string> vocab;
  int64_t iteration = 0;
  double best_bleu = -1;
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();  // training options and the like
};
// The agent model the checkpoint was trained with (extra "agent"; checkpoints from before the
// switch existed were trained with the continuous agent).
AgentModel checkpoint_agent(const CheckpointInfo& info, const std::string& path);
void save_checkpoint(const std::string& path, Speaker& model, const CheckpointInfo& info,
                     torch::optim::Adam* optimizer = nullptr);
// InputError naming the file (and the tensor) when it is not a speaker checkpoint or does not fit.
Speaker load_checkpoint(const std::string& path, CheckpointInfo* info, torch::Device device = torch::kCPU);
// Adam's moments and the CPU RNG state of a checkpoint saved with its optimizer, into an
// optimizer built over `model`'s parameters.
void restore_training_state(const std::string& path, Speaker& model, torch::optim::Adam& optimizer);
CheckpointInfo read_checkpoint_info(const std::string& path);

struct TrainOptions {
  std::string connectivity, store, train_file, val_file, vocab_file, output_dir, resume;
  SpeakerConfig model;  // feature_dim, store_dim and vocab are filled from the data
  int min_count = 5;    // when the vocabulary is built from the training instructions
  int batch = 64;
  int64_t iterations = 80000;
  double lr = 1e-4, clip = 40;
  int64_t val_every = 1000, log_every = 100;
  int val_paths = 0;  // 0: all of the validation file
  uint64_t seed = 0;
  int threads = 1;
  std::string device = "cpu";
  AgentModel agent = AgentModel::kDiscretized;
};
// Writes output_dir/{best,last}.safetensors, vocab.txt and train_log.tsv (iteration, train
// loss, validation loss, validation BLEU-4, seconds). Returns the best validation BLEU-4.
double train_speaker(const TrainOptions& o);

struct DecodeOptions {
  enum class Mode { kArgmax, kSample, kBeam } mode = Mode::kArgmax;
  int per_path = 1;       // instructions per path (sampling: draws; beam: the best of the beam)
  int beam = 5;
  double length_penalty = 1.0;  // beam: rank by logprob / length^alpha (0: raw log-probability)
  double temperature = 1.0;
  int top_k = 0;          // 0: no limit
  double top_p = 1.0;
  int max_length = 80;    // words, EOS excluded
  uint64_t seed = 0;
  int batch = 64;         // paths per forward pass
  int threads = 1;        // workers, each decoding whole batches with a single-threaded BLAS
};
bool decode_mode_from_name(const std::string& name, DecodeOptions::Mode* out);

struct Generated {
  std::vector<int32_t> words;  // without BOS and EOS
  double logprob = 0;          // the model's log-probability of words + EOS (temperature 1)
};
// For each path, per_path instructions. Deterministic for the seed: sampling draws for path i
// depend on (seed, path_ids[i], k) only, batches are formed from whole `batch`-sized slices, and
// each batch is computed by one worker with a single-threaded BLAS, whatever o.threads is.
std::vector<std::vector<Generated>> generate(Speaker& model, const SpeakerWorld& world,
                                             const std::vector<SpeakerPath>& paths,
                                             const std::vector<int64_t>& path_ids, const R2RVocab& vocab,
                                             const DecodeOptions& o, torch::Device device = torch::kCPU);

// BLEU (both length rules), CIDEr-D and average length of hypotheses against references.
struct SpeakerScores {
  BleuScore closest, shortest;
  double cider_d = 0, average_length = 0;
  size_t count = 0;
};
SpeakerScores score_instructions(const std::vector<Tokens>& hypotheses, const std::vector<std::vector<Tokens>>& references);



}  // namespace navforge
