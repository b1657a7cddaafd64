#pragma once
// Writing instructions with a trained speaker: argmax, sampling and beam search (docs/speaker.md).
#include <cstdint>
#include <vector>

#include <torch/torch.h>

#include "navforge/formats/tokenizer.h"
#include "navforge/speaker/speaker.h"
#include "navforge/speaker/speaker_data.h"

namespace navforge {

struct SpeakerDecodeOptions {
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
// Sampling one word: u in [0, 1) walks the words in order of falling probability (ties: the
// lower id first), cut to top_k (0: all) and then to the shortest prefix whose mass reaches
// top_p, scaled by that prefix's mass. `scratch` holds the order between calls (one per thread).
struct WordOrderScratch {
  std::vector<uint64_t> keys, spare;  // inverted probability bits << 32 | word id
};
int draw_word(const float* probs, int v, int top_k, double top_p, double u, WordOrderScratch& scratch);

bool speaker_decode_mode_from_name(const std::string& name, SpeakerDecodeOptions::Mode* out);

struct GeneratedInstruction {
  std::vector<int32_t> words;  // without BOS and EOS
  double logprob = 0;          // the model's log-probability of words + EOS (temperature 1)
};
// For each path, per_path instructions. Deterministic for the seed: sampling draws for path i
// depend on (seed, path_ids[i], k) only, batches are formed from whole `batch`-sized slices, and
// each batch is computed by one worker with a single-threaded BLAS, whatever o.threads is.
std::vector<std::vector<GeneratedInstruction>> generate_instructions(Speaker& model, const SpeakerWorld& world,
                                             const std::vector<SpeakerPath>& paths,
                                             const std::vector<int64_t>& path_ids, const R2RVocab& vocab,
                                             const SpeakerDecodeOptions& o, torch::Device device = torch::kCPU);

}  // namespace navforge
