#pragma once
// train-follower and run-follower (docs/follower.md): the EnvDrop follower trained in the
// navigation environment (nav/env.h) by imitation of the shortest-path teacher — with the
// teacher's actions taken (teacher forcing) or actions sampled from the policy (student
// forcing, EnvDrop's "sample" feedback) — validated by SR/SPL, checkpointed best and last, resumed
// exactly; and rollouts (greedy, or the random-walk and shortest-path baselines) into R2R's
// submission format.
#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "navforge/follower/follower.h"
#include "navforge/formats/tokenizer.h"
#include "navforge/nav/env.h"
#include "navforge/nav/metrics.h"

namespace navforge {

// One instruction of an R2R-format file as an episode: instr_id "<path_id>_<j>", start, goal,
// heading, the encoded words (BOS … EOS, EnvDrop's tokenizer, at most 80) and the gold path.
struct FollowerEpisode {
  std::string instr_id;
  NavEpisode nav;
  std::vector<int64_t> words;
  std::vector<std::string> gold;
};
std::vector<FollowerEpisode> load_episodes(const std::string& file, const R2RVocab& vocab, size_t max_length = 80);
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

struct FollowerTrainOptions {
  std::string connectivity, store, train_file, val_file, vocab_file, output_dir, resume;
  std::vector<std::string> aug_files;  // speaker-synthesized instructions mixed into training
  FollowerConfig model;                // vocab and feature sizes are filled from the data
  std::string feedback = "sample";     // teacher | sample
  int batch = 64, max_steps = 20, min_count = 5, val_episodes = 0;
  int64_t iterations = 10000, val_every = 1000, log_every = 100;
  double lr = 1e-4, clip = 40;
  uint64_t seed = 0;
  int threads = 1;
  std::string device = "cpu";
};
// Writes output_dir/{best,last}.safetensors, vocab.txt and train_log.tsv (iteration, train loss,
// validation SR and SPL, seconds). Returns the best validation SR.
double train_follower(const FollowerTrainOptions& o);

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
// R2R's submission JSON of rollouts.
std::string submission_json(const NavEnv& env, const std::vector<FollowerEpisode>& episodes,
                            const std::vector<std::vector<RolloutPoint>>& rollouts);
// SR and SPL (and the rest) of rollouts against the episodes' gold paths.
NavScores score_rollouts(const NavEnv& env, const std::vector<FollowerEpisode>& episodes,
                         const std::vector<std::vector<RolloutPoint>>& rollouts);

}  // namespace navforge
