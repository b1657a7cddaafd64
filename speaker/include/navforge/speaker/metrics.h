#pragma once
// Corpus metrics for generated instructions: BLEU-1..4 (Papineni et al.) and CIDEr-D
// (Vedantam et al., as coco-caption computes it). Tokens are the R2R tokenizer's words.
#include <string>
#include <vector>

namespace navforge {

using Tokens = std::vector<std::string>;

enum class BleuLength {
  kClosest,   // the reference length closest to the candidate's (ties: the shorter); Moses, NLTK, coco-caption
  kShortest,  // the shortest reference (EnvDrop's speaker evaluation)
};

struct BleuScore {
  double bleu[4] = {0, 0, 0, 0};  // BLEU-1..4, cumulative (geometric mean of 1..n precisions), no smoothing
  double precision[4] = {0, 0, 0, 0};
  double brevity_penalty = 0;
  long long hypothesis_length = 0, reference_length = 0;
};

// hypotheses[i] is scored against references[i] (any number of references each).
BleuScore corpus_bleu(const std::vector<Tokens>& hypotheses, const std::vector<std::vector<Tokens>>& references,
                      BleuLength length = BleuLength::kClosest);

// CIDEr-D: tf-idf n-grams (1..4) with idf from the references of the corpus, clipped counts,
// Gaussian length penalty (sigma 6), times 10, averaged over the corpus.
double corpus_cider_d(const std::vector<Tokens>& hypotheses, const std::vector<std::vector<Tokens>>& references);

// BLEU (both length rules), CIDEr-D and average length of hypotheses against references.
struct SpeakerScores {
  BleuScore closest, shortest;
  double cider_d = 0, average_length = 0;
  size_t count = 0;
};
SpeakerScores score_instructions(const std::vector<Tokens>& hypotheses, const std::vector<std::vector<Tokens>>& references);

}  // namespace navforge
