// run-follower: a follower checkpoint (or a baseline policy) over an R2R-format split -> R2R's
// submission format (score it with eval-nav).
#include <thread>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/follower/training.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/nn/torch_io.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Decode a split with a follower (greedy) or a baseline policy into R2R's submission format.", "run-follower"};
  std::string conn, store, split, out, checkpoint, policy_name = "greedy", device = "cpu", vocab_file, word_features;
  bool blind = false;
  int batch = 64, max_steps = 20, random_steps = 5;
  uint64_t seed = 0;
  int threads = int(std::max(1u, std::thread::hardware_concurrency()));
  add_connectivity_option(app, &conn);
  app.add_option("--split", split, "R2R-format file to navigate")->required();
  app.add_option("-o,--output", out, "submission JSON")->required();
  app.add_option("--follower", checkpoint, "a train-follower checkpoint (for --policy greedy)");
  app.add_option("--features", store, "the feature store the follower was trained with");
  app.add_option("--word-features", word_features, "a feature-based follower's `encode` output of --split");
  app.add_flag("--blind", blind, "read the store's features as zeros (as the follower was trained with --blind)");
  app.add_option("--vocab", vocab_file, "vocabulary for the baselines' instruction encoding (default: built from the split)");
  app.add_option("--policy", policy_name, "greedy (the follower), random (a random walk) or shortest (the oracle)")
      ->capture_default_str();
  app.add_option("--random-steps", random_steps, "moves of the random walk before it stops")->capture_default_str();
  app.add_option("--max-steps", max_steps, "moves before an episode is cut")->capture_default_str();
  app.add_option("--batch", batch, "episodes at a time")->capture_default_str();
  app.add_option("--seed", seed, "the random walk's seed")->capture_default_str();
  add_threads_option(app, &threads);
  add_device_option(app, &device);
  return tool_main(app, argc, argv, [&] {
    Policy policy;
    if (!policy_from_name(policy_name, &policy)) throw InputError("", "--policy", "'" + policy_name + "' is unknown");
    if (policy == Policy::kGreedy && checkpoint.empty()) throw InputError("", "--follower", "greedy decoding needs a checkpoint");
    if (batch < 1 || max_steps < 1) throw InputError("", "--batch", "batch and --max-steps must be positive");
    set_torch_threads(threads);
    const torch::Device dev = parse_device(device);
    std::unique_ptr<Follower> model;
    std::unique_ptr<WordFeatures> features;
    std::vector<FollowerEpisode> episodes;
    if (policy == Policy::kGreedy) {
      FollowerCheckpoint info;
      model = std::make_unique<Follower>(load_follower(checkpoint, &info, dev));
      if (!word_features.empty()) features = std::make_unique<WordFeatures>(word_features);
      episodes = episodes_for(info, split, features.get());
    } else {  // the baselines read no words
      std::vector<std::string> texts;
      if (vocab_file.empty())
        for (auto& p : read_r2r(split)) texts.insert(texts.end(), p.instructions.begin(), p.instructions.end());
      episodes = load_episodes(split, vocab_file.empty() ? R2RVocab::build(texts, 1) : R2RVocab::read(vocab_file));
    }
    std::unique_ptr<FeatureStore> fs;
    if (!store.empty()) fs = std::make_unique<FeatureStore>(store);
    if (model && (*model)->config().feature_dim != (fs ? fs->info().dim : 0) + 128)
      throw InputError(checkpoint, "config", "the follower takes features of size " +
                                                 std::to_string((*model)->config().feature_dim - 128) + ", --features gives " +
                                                 std::to_string(fs ? fs->info().dim : 0));
    NavEnvOptions eo;
    eo.max_steps = max_steps;
    eo.threads = threads;
    eo.blind = blind;
    NavEnv env(conn, scans_of(episodes), fs.get(), eo);
    const auto rollouts = rollout(model.get(), env, episodes, policy, batch, dev, seed, random_steps);
    write_file_atomic(out, submission_json(submission(env, episodes, rollouts)));
    const NavScores s = score_rollouts(env, episodes, rollouts);
    std::fprintf(stderr, "run-follower: %s on %lld episodes: SR %.4f SPL %.4f nDTW %.4f NE %.2f TL %.2f -> %s\n",
                 policy_name.c_str(), (long long)s.episodes, s.mean.sr, s.mean.spl, s.mean.ndtw, s.mean.ne, s.mean.tl,
                 out.c_str());
  });
}
