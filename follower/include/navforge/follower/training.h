#pragma once
// train-follower and run-follower (docs/follower.md): the EnvDrop follower trained in the
// navigation environment (nav/env.h) by imitation of the shortest-path teacher — with the
// teacher's actions taken (teacher forcing) or actions sampled from the policy (student
// forcing, EnvDrop's "sample" feedback) — validated by SR/SPL, checkpointed best and last, resumed
// exactly, optionally with EnvDrop's A2C reinforcement loss beside the imitation; and rollouts
// (greedy, or the random-walk and shortest-path baselines) into R2R's submission format.
#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "navforge/follower/follower.h"
#include "navforge/formats/tokenizer.h"
#include "navforge/nav/env.h"
#include "navforge/nav/metrics.h"
#include "navforge/nn/training_loop.h"
#include "navforge/formats/shard.h"

namespace navforge {

// The contextual word features `encode` writes (schema navforge.instruction_features): row i is
// one instruction's [num_tokens, H] features, in the order of the R2R files it encoded.
class WordFeatures {
 public:
  explicit WordFeatures(const std::string& file);  // InputError naming the file and the tensor
  const std::string& path() const { return reader_.path(); }
  int dim() const { return dim_; }
  int64_t rows() const { return rows_; }
  const std::string& instr_id(int64_t row) const { return ids_[size_t(row)]; }
  int num_tokens(int64_t row) const { return lengths_[size_t(row)]; }
  // The row's first num_tokens x dim values as floats.
  void copy_row(int64_t row, float* out) const;

 private:
  ShardReader reader_;
  const TensorView* features_ = nullptr;
  int64_t rows_ = 0, max_length_ = 0;
  int dim_ = 0;
  std::vector<std::string> ids_;
  std::vector<int32_t> lengths_;
};

// One instruction of an R2R-format file as an episode: instr_id "<path_id>_<j>", start, goal,
// heading, the encoded words and the gold path; for a feature-based follower, its row of word features.
struct FollowerEpisode {
  std::string instr_id;
  NavEpisode nav;
  std::vector<int64_t> words;
  std::vector<std::string> gold;
  const WordFeatures* word_features = nullptr;
  int64_t feature_row = -1;
};
// Words by EnvDrop's tokenizer (BOS … EOS, at most max_length) …
std::vector<FollowerEpisode> load_episodes(const std::string& file, const R2RVocab& vocab, size_t max_length = 80);
// … or by BERT's WordPiece as `encode` and pretrain-shards tokenize ([CLS] … [SEP] per sentence).
std::vector<FollowerEpisode> load_episodes(const std::string& file, const WordPiece& vocab, size_t max_length = 80);
// Points episodes[first …] at the rows of `features`, which must hold exactly those instructions
// in order (InputError naming the file and the first instr_id that differs).
void attach_word_features(std::vector<FollowerEpisode>& episodes, size_t first, const WordFeatures& features);
std::vector<std::string> scans_of(const std::vector<FollowerEpisode>& episodes);

struct FollowerCheckpoint {
  FollowerConfig config;
  std::vector<std::string> vocab;
  int64_t iteration = 0;
  double best_sr = -1, best_spl = -1;
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
};
void save_follower(const std::string& path, Follower& model, const FollowerCheckpoint& info, torch::optim::Adam* optimizer);
Follower load_follower(const std::string& path, FollowerCheckpoint* info, torch::Device device = torch::kCPU);
// The episodes of an R2R-format file as a follower of this checkpoint reads them: words by its
// R2R vocabulary or (prevalent) its BERT tokens; a feature-based follower needs `features`.
std::vector<FollowerEpisode> episodes_for(const FollowerCheckpoint& info, const std::string& file,
                                          const WordFeatures* features);

struct FollowerTrainOptions {
  std::string connectivity, store, train_file, val_file, vocab_file, output_dir, resume;
  std::vector<std::string> aug_files;  // speaker-synthesized instructions mixed into training
  // How the aug episodes join the human ones (FollowerBatches): pool, alternate or first; with first,
  // the aug episodes' share of the iterations (0: half of them).
  std::string aug_mixing = "pool";
  int64_t aug_iterations = 0;
  FollowerConfig model;                // vocab and feature sizes are filled from the data
  // The language input (FollowerConfig::language): `features` reads train_features (and one
  // aug_features per aug file, val_features for val); `prevalent` starts from the encoder of
  // prevalent_checkpoint and tokenizes with bert_vocab.
  std::string train_features, val_features, prevalent_checkpoint, bert_vocab;
  std::vector<std::string> aug_features;
  // What a batch trains on (docs/follower.md, "Training"), as EnvDrop's --feedback:
  //   sample:  EnvDrop's default: the teacher-forced imitation loss x ml_weight + A2C;
  //   teacher: the teacher-forced imitation loss alone;
  //   student: the imitation loss along actions drawn from the policy (R2R's seq2seq "sample").
  std::string feedback = "sample";
  // EnvDrop's A2C: a second, sampled rollout per batch whose reward is progress toward the goal
  // (+1 closer, -1 farther) and ±2 for stopping within 3 m or not; loss = A2C + ml_weight x imitation.
  // Always on for `sample`; `a2c` adds it to `teacher` (= sample) or `student`.
  bool a2c = false;
  double ml_weight = 0.2, gamma = 0.9, entropy_weight = 0.01;
  bool blind = false;                  // the store's features as zeros (NavEnvOptions::blind)
  int batch = 64, max_steps = 20, min_count = 5, val_episodes = 0;
  int64_t iterations = 10000, val_every = 1000, log_every = 100;
  double lr = 1e-4, clip = 40;
  uint64_t seed = 0;
  int threads = 1;
  std::string device = "cpu";
};
// The episodes of each training iteration's batch, from the `human` episodes of --train followed
// by the `aug` episodes of --aug (docs/follower.md, "Training"):
//   pool:      one pool of both, each epoch a seeded order of all of it (Speaker-Follower's and
//              R2R's simple mixing; with 4x more aug episodes than human, 4 batch rows in 5 are aug);
//   alternate: EnvDrop's: a batch of human episodes at even iterations and one of aug episodes at
//              odd ones, each pool with its own epoch orders, so half the batches are human
//              whatever the files' sizes;
//   first:     Speaker-Follower's schedule: the first `aug_iterations` batches from the aug episodes
//              alone, then the human ones alone (pre-train on the augmentation, fine-tune on the
//              original data), each pool with its own epoch orders.
// Orders are drawn from (seed, epoch): a resumed run draws the same batches.
class FollowerBatches {
 public:
  FollowerBatches(size_t human, size_t aug, int64_t batch, uint64_t seed, const std::string& mixing,
                  int64_t aug_iterations = 0);
  std::vector<size_t> batch(int64_t it);  // indices into human + aug

 private:
  std::vector<size_t> aug_batch(int64_t k);  // the aug pool's k-th batch, as indices into human + aug
  enum class Mixing { kPool, kAlternate, kFirst };  // the three above; kPool when there are no aug episodes
  size_t human_;
  Mixing mixing_;
  int64_t aug_iterations_;
  EpochBatches all_, human_batches_, aug_batches_;
};

// Writes output_dir/{best,last}.safetensors, vocab.txt and train_log.tsv (iteration, train loss,
// validation SR and SPL, seconds). Returns the best validation SR.
double train_follower(const FollowerTrainOptions& o);

// EnvDrop's A2C reward for one step: STOP (`stopped`) is +2 within kSuccessDistance of the goal,
// else -2; a move is +1 if the distance to the goal fell, -1 if it rose, 0 if unchanged.
float a2c_reward(bool stopped, double distance_before, double distance_after);
// The discounted returns R_t = r_t + gamma · R_{t+1} of T steps of B episodes (rewards[t][b]),
// starting from R_T = bootstrap[b] (the critic's value where an episode was cut, 0 where it stopped).
std::vector<std::vector<float>> discounted_returns(const std::vector<std::vector<float>>& rewards,
                                                   std::vector<float> bootstrap, double gamma);

enum class Policy { kGreedy, kRandom, kShortest };
bool policy_from_name(const std::string& name, Policy* out);
struct RolloutPoint {
  int viewpoint;
  double heading, elevation;
};
// Rollouts of every episode in batches; model may be null for the baselines. The random walk
// takes a uniformly random candidate each step and stops after random_steps moves.
std::vector<std::vector<RolloutPoint>> rollout(Follower* model, NavEnv& env, const std::vector<FollowerEpisode>& episodes,
                                               Policy policy, int batch, torch::Device device, uint64_t seed,
                                               int random_steps = 5);
// The rollouts as an R2R submission (formats/r2r.h: submission_json writes it, eval-nav reads it).
std::vector<Trajectory> submission(const NavEnv& env, const std::vector<FollowerEpisode>& episodes,
                                   const std::vector<std::vector<RolloutPoint>>& rollouts);
// SR and SPL (and the rest) of rollouts against the episodes' gold paths.
NavScores score_rollouts(const NavEnv& env, const std::vector<FollowerEpisode>& episodes,
                         const std::vector<std::vector<RolloutPoint>>& rollouts);

}  // namespace navforge
