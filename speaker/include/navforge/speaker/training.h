#pragma once
// Training the speaker (docs/speaker.md): its data, checkpoints and decoding are in corpus.h,
// checkpoint.h and decoding.h.
#include <cstdint>
#include <string>

#include "navforge/sampler/geometry.h"
#include "navforge/speaker/checkpoint.h"
#include "navforge/speaker/corpus.h"
#include "navforge/speaker/decoding.h"
#include "navforge/speaker/speaker.h"

namespace navforge {

struct SpeakerTrainOptions {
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
double train_speaker(const SpeakerTrainOptions& o);

}  // namespace navforge
