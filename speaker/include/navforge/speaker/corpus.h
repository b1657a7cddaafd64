#pragma once
// The speaker's training and evaluation data: R2R paths with their encoded instructions, and
// batches of model inputs (docs/speaker.md).
#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "navforge/formats/r2r.h"
#include "navforge/formats/tokenizer.h"
#include "navforge/speaker/metrics.h"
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
SpeakerCorpus load_speaker_corpus(const SpeakerWorld& world, const std::string& file, const R2RVocab& vocab,
                          bool need_instructions, size_t max_length = 80);

// Batched model inputs for some paths of a corpus; without views (views undefined) for
// SpeakerImpl::encode_streaming.
struct SpeakerBatch {
  torch::Tensor actions, views, lengths;
};
SpeakerBatch make_speaker_batch(const SpeakerWorld& world, const std::vector<const SpeakerPath*>& paths, torch::Device device,
                                bool with_views = true);

}  // namespace navforge
