#pragma once
// Pre-training the PREVALENT encoder on navforge's pre-training shards (docs/pretrain.md), and
// encoding instructions with a trained one.
//
// A checkpoint is one safetensors file (schema navforge.prevalent, docs/formats.md): the
// parameters "model.<name>" (F32), and in checkpoints saved for resuming AdamW's moments
// "adamw.<name>.exp_avg(_sq)" and the CPU RNG state, with metadata: config, step, epoch,
// position in the epoch, the training options and the data's manifest sha256.
#include <cstdint>
#include <string>
#include <vector>

#include "navforge/features/orientation.h"
#include "navforge/nn/torch_io.h"
#include "navforge/corpus/pretrain_reader.h"
#include "navforge/pretrain/model.h"

namespace navforge {

enum class PretrainLoss { kBoth, kMlm, kAction };
bool pretrain_loss_from_name(const std::string& name, PretrainLoss* out);  // both | mlm | action

struct PretrainOptions {
  std::string data, features, val_data, output_dir, resume;
  PrevalentConfig model;  // vocab and visual_dim are taken from the data
  PretrainLoss loss = PretrainLoss::kBoth;
  int batch = 96, accumulate = 1;
  int64_t steps = 1000;     // the schedule's length
  int64_t stop_after = 0;   // stop (with a resumable checkpoint) at this step; 0: at `steps`
  double lr = 5e-5, warmup = 0.1, weight_decay = 0.01, clip = 1.0;  // warmup: fraction of the steps
  double mask_probability = 0.15;
  AngleLayout layout = AngleLayout::kBlocked;
  bool shuffle_epochs = true;
  int64_t eval_every = 200, eval_batches = 0, log_every = 50;  // eval_batches 0: all of val_data
  uint64_t seed = 0;
  int threads = 1;
  std::string device = "cpu";
};

struct PretrainMetrics {
  double loss = 0, mlm_loss = 0, action_loss = 0, mlm_accuracy = 0, action_accuracy = 0;
  int64_t samples = 0, masked = 0;
};

// Loss and accuracies on a reader's first batches (epoch 0 masking: the same tokens every time).
PretrainMetrics evaluate(Prevalent& model, const PretrainReader& reader, int batch, int64_t max_batches,
                         torch::Device device);
// Trains; writes output_dir/{last,best}.safetensors and train_log.tsv (step, lr, train loss,
// MLM and action loss and accuracy, validation loss and accuracies, seconds). A resumed run
// (`resume` = a last.safetensors) continues exactly where the checkpoint stopped. Returns the
// last validation metrics (or the last training ones without val_data).
PretrainMetrics pretrain(const PretrainOptions& options);

struct PrevalentCheckpoint {
  PrevalentConfig config;
  int64_t step = 0, epoch = 0, position = 0;
  double best = -1;  // best validation score so far (MLM + action accuracy)
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
};
void save_prevalent(const std::string& path, Prevalent& model, const PrevalentCheckpoint& info,
                    torch::optim::AdamW* optimizer = nullptr);
Prevalent load_prevalent(const std::string& path, PrevalentCheckpoint* info, torch::Device device = torch::kCPU);

struct EncodeOptions {
  int max_length = 80;
  bool split_sentences = true;
  bool f16 = true;
  int batch = 64, threads = 1;
  std::string device = "cpu";
};
// Contextual word features of every instruction of R2R-format files, the language stream's
// output (docs/formats.md, navforge.instruction_features): features [n, L, hidden], num_tokens,
// input_ids and instr_ids ("<path_id>_<j>"). Returns the number of instructions.
int64_t encode_instructions(const std::string& checkpoint, const std::vector<std::string>& r2r_files,
                            const std::string& bert_vocab, const std::string& out_file, const EncodeOptions& options);

}  // namespace navforge
