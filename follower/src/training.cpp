#include "navforge/follower/training.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/cli.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/random.h"
#include "navforge/nn/torch_io.h"

namespace navforge {
namespace fs = std::filesystem;

namespace {
const char* kSchema = "navforge.follower";
constexpr int kSchemaVersion = 1;

}  // namespace

std::vector<FollowerEpisode> load_episodes(const std::string& file, const R2RVocab& vocab, size_t max_length) {
  std::vector<FollowerEpisode> out;
  for (const R2RPath& p : read_r2r(file))
    for (size_t j = 0; j < p.instructions.size(); ++j) {
      FollowerEpisode e;
      e.instr_id = std::to_string(p.path_id) + "_" + std::to_string(j);
      e.nav = {p.scan, p.path.front(), p.path.back(), p.heading};
      for (int32_t id : vocab.encode(p.instructions[j], max_length))
        if (id != R2RVocab::kPad) e.words.push_back(id);
      e.gold = p.path;
      out.push_back(std::move(e));
    }
  if (out.empty()) throw InputError(file, "", "holds no instructions");
  return out;
}

std::vector<std::string> scans_of(const std::vector<FollowerEpisode>& episodes) {
  std::set<std::string> s;
  for (auto& e : episodes) s.insert(e.nav.scan);
  return {s.begin(), s.end()};
}

void save_follower(const std::string& path, Follower& model, const FollowerCheckpoint& info, torch::optim::Adam* opt) {
  ShardWriter w;
  add_parameters(w, *model);
  if (opt) add_adam_state(w, *model, *opt);
  set_checkpoint_header(w, kSchema, kSchemaVersion, {info.config.to_json(), info.vocab, info.iteration, info.extra});
  w.set_metadata("best", nlohmann::json({{"sr", info.best_sr}, {"spl", info.best_spl}}).dump());
  w.write(path);
}

Follower load_follower(const std::string& path, FollowerCheckpoint* info, torch::Device device) {
  ShardReader r(path);
  const CheckpointHeader h = read_checkpoint_header(r, kSchema, kSchemaVersion, "follower");
  try {
    info->config = FollowerConfig::from_json(h.config);
    const auto best = nlohmann::json::parse(r.metadata("best"));
    info->best_sr = best.at("sr").get<double>();
    info->best_spl = best.at("spl").get<double>();
  } catch (const std::exception& e) {
    throw InputError(path, "metadata", std::string("checkpoint description is damaged: ") + e.what());
  }
  info->vocab = h.vocab;
  info->iteration = h.iteration;
  info->extra = h.extra;
  if (int(info->vocab.size()) != info->config.vocab) throw InputError(path, "vocab", "vocabulary size disagrees with the config");
  Follower model(info->config);
  copy_parameters(r, *model);
  model->to(device);
  return model;
}

bool policy_from_name(const std::string& name, Policy* out) {
  if (name == "greedy") *out = Policy::kGreedy;
  else if (name == "random") *out = Policy::kRandom;
  else if (name == "shortest") *out = Policy::kShortest;
  else return false;
  return true;
}

namespace {
// One batch's observations as tensors, from reused host buffers.
struct StepInputs {
  std::vector<float> views, cands;
  std::vector<uint8_t> valid;
  torch::Tensor views_t, cands_t, valid_t;
  void fill(const NavEnv& env, torch::Device device) {
    const int64_t B = int64_t(env.size()), F = env.feature_dim(), K = env.max_candidates();
    views.resize(size_t(B * 36 * F));
    cands.assign(size_t(B * (K + 1) * F), 0.0f);
    valid.assign(size_t(B * (K + 1)), 0);
    for (int64_t b = 0; b < B; ++b) {
      env.observe(size_t(b), &views[size_t(b * 36 * F)], &cands[size_t((b * (K + 1) + 1) * F)]);
      valid[size_t(b * (K + 1))] = 1;  // STOP
      const int n = env.done(size_t(b)) ? int(K) : env.num_candidates(size_t(b));
      for (int k = 1; k <= n; ++k) valid[size_t(b * (K + 1) + k)] = 1;
    }
    // Copies: autograd keeps them for the backward pass, and the buffers are refilled next step.
    views_t = torch::from_blob(views.data(), {B, 36, F}, torch::kFloat).to(device, /*non_blocking=*/false, /*copy=*/true);
    cands_t = torch::from_blob(cands.data(), {B, K + 1, F}, torch::kFloat).to(device, false, true);
    valid_t = torch::from_blob(valid.data(), {B, K + 1}, torch::kUInt8).to(torch::kBool).to(device);
  }
  // The angle feature (last 128 dims) of each environment's chosen candidate; zeros for STOP.
  torch::Tensor chosen_angles(const std::vector<int>& actions, int64_t F, int64_t K, torch::Device device) const {
    const int64_t B = int64_t(actions.size());
    torch::Tensor out = torch::zeros({B, 128});
    float* o = out.data_ptr<float>();
    for (int64_t b = 0; b < B; ++b)
      if (actions[size_t(b)] > 0)
        std::memcpy(o + b * 128, &cands[size_t((b * (K + 1) + actions[size_t(b)]) * F + (F - 128))], 128 * 4);
    return out.to(device);
  }
};

std::pair<torch::Tensor, torch::Tensor> word_batch(const std::vector<const FollowerEpisode*>& eps, torch::Device device) {
  size_t L = 1;
  for (auto* e : eps) L = std::max(L, e->words.size());
  torch::Tensor words = torch::zeros({int64_t(eps.size()), int64_t(L)}, torch::kLong);
  torch::Tensor lengths = torch::zeros({int64_t(eps.size())}, torch::kLong);
  for (size_t b = 0; b < eps.size(); ++b) {
    std::memcpy(words[int64_t(b)].data_ptr<int64_t>(), eps[b]->words.data(), eps[b]->words.size() * 8);
    lengths[int64_t(b)] = int64_t(std::max<size_t>(1, eps[b]->words.size()));
  }
  return {words.to(device), lengths};
}

std::vector<NavEpisode> nav_of(const std::vector<const FollowerEpisode*>& eps) {
  std::vector<NavEpisode> out;
  for (auto* e : eps) out.push_back(e->nav);
  return out;
}
}  // namespace

std::vector<std::vector<RolloutPoint>> rollout(Follower* model, NavEnv& env, const std::vector<FollowerEpisode>& episodes,
                                               Policy policy, int batch, torch::Device device, uint64_t seed,
                                               int random_steps) {
  if (policy == Policy::kGreedy && !model) throw std::logic_error("greedy rollouts need a model");
  torch::NoGradGuard no_grad;
  if (model) (*model)->eval();
  std::vector<std::vector<RolloutPoint>> out(episodes.size());
  StepInputs in;
  for (size_t first = 0; first < episodes.size(); first += size_t(batch)) {
    std::vector<const FollowerEpisode*> part;
    for (size_t i = first; i < std::min(episodes.size(), first + size_t(batch)); ++i) part.push_back(&episodes[i]);
    env.reset(nav_of(part));
    for (size_t b = 0; b < part.size(); ++b) out[first + b].push_back({env.viewpoint(b), env.pose(b).heading, env.pose(b).elevation});
    FollowerContext ctx;
    FollowerState state;
    torch::Tensor angles;
    if (model) {
      auto [words, lengths] = word_batch(part, device);
      ctx = (*model)->encode(words, lengths, &state);
      angles = torch::zeros({int64_t(part.size()), 128}, torch::TensorOptions().device(device));
    }
    std::vector<int> actions(part.size(), 0);
    for (int t = 0; !env.all_done(); ++t) {
      if (model) {
        in.fill(env, device);
        auto logits = (*model)->step(ctx, angles, in.views_t, in.cands_t, in.valid_t, &state);
        auto best = logits.argmax(1).to(torch::kCPU);
        for (size_t b = 0; b < part.size(); ++b) actions[b] = int(best[int64_t(b)].item<int64_t>());
        angles = in.chosen_angles(actions, env.feature_dim(), env.max_candidates(), device);
      }
      for (size_t b = 0; b < part.size(); ++b) {
        if (env.done(b)) continue;
        if (policy == Policy::kShortest) actions[b] = env.teacher_action(b);
        if (policy == Policy::kRandom) {
          Rng rng(hash_combine(hash_combine(seed, uint64_t(first + b)), uint64_t(t)));
          actions[b] = t >= random_steps ? 0 : 1 + int(rng.below(uint64_t(env.num_candidates(b))));
        }
      }
      std::vector<char> live(part.size());
      for (size_t b = 0; b < part.size(); ++b) live[b] = !env.done(b);
      env.step(actions);
      for (size_t b = 0; b < part.size(); ++b)
        if (live[b] && actions[b] > 0)
          out[first + b].push_back({env.viewpoint(b), env.pose(b).heading, env.pose(b).elevation});
    }
  }
  return out;
}

std::string submission_json(const NavEnv& env, const std::vector<FollowerEpisode>& episodes,
                            const std::vector<std::vector<RolloutPoint>>& rollouts) {
  std::string out = "[";
  for (size_t i = 0; i < episodes.size(); ++i) {
    const HouseGraph& g = env.graph_of(episodes[i].nav.scan);
    out += i ? ",\n{\"instr_id\":" : "\n{\"instr_id\":";
    append_json_string(out, episodes[i].instr_id);
    out += ",\"trajectory\":[";
    for (size_t k = 0; k < rollouts[i].size(); ++k) {
      if (k) out += ',';
      out += '[';
      append_json_string(out, g.id(rollouts[i][k].viewpoint));
      out += ',';
      append_json_double(out, rollouts[i][k].heading);
      out += ',';
      append_json_double(out, rollouts[i][k].elevation);
      out += ']';
    }
    out += "]}";
  }
  out += "\n]\n";
  return out;
}

NavScores score_rollouts(const NavEnv& env, const std::vector<FollowerEpisode>& episodes,
                         const std::vector<std::vector<RolloutPoint>>& rollouts) {
  std::vector<EpisodeScores> s;
  for (size_t i = 0; i < episodes.size(); ++i) {
    const HouseGraph& g = env.graph_of(episodes[i].nav.scan);
    std::vector<int> walk, gold = g.walk(episodes[i].gold, episodes[i].instr_id, "gold path");
    for (auto& p : rollouts[i]) walk.push_back(p.viewpoint);
    s.push_back(score_episode(env.paths_of(episodes[i].nav.scan), walk, gold));
  }
  return average(s);
}

double train_follower(const FollowerTrainOptions& o) {
  set_torch_threads(o.threads);
  const torch::Device device = parse_device(o.device);
  if (o.batch < 1 || o.iterations < 1 || o.val_every < 1 || o.log_every < 1 || !(o.lr > 0) || o.max_steps < 1)
    throw InputError("", "options", "batch, iterations, --val-every, --log-every, --max-steps and --lr must be positive");
  if (o.feedback != "teacher" && o.feedback != "sample")
    throw InputError("", "--feedback", "'" + o.feedback + "' is not teacher or sample");
  if (o.model.hidden < 2 || o.model.hidden % 2) throw InputError("", "--hidden", "must be an even number of at least 2");
  // The vocabulary: a file, or built from the training instructions; a resumed run keeps its own.
  std::vector<std::string> texts;
  for (auto& p : read_r2r(o.train_file)) texts.insert(texts.end(), p.instructions.begin(), p.instructions.end());
  const R2RVocab vocab = o.vocab_file.empty() ? R2RVocab::build(texts, o.min_count) : R2RVocab::read(o.vocab_file);
  std::vector<FollowerEpisode> train = load_episodes(o.train_file, vocab);
  for (auto& f : o.aug_files)
    for (auto& e : load_episodes(f, vocab)) train.push_back(std::move(e));
  std::vector<FollowerEpisode> val;
  if (!o.val_file.empty()) {
    val = load_episodes(o.val_file, vocab);
    if (o.val_episodes > 0 && size_t(o.val_episodes) < val.size()) val.resize(size_t(o.val_episodes));
  }
  std::vector<std::string> scans = scans_of(train);
  for (auto& s : scans_of(val)) scans.push_back(s);
  std::sort(scans.begin(), scans.end());
  scans.erase(std::unique(scans.begin(), scans.end()), scans.end());
  std::unique_ptr<FeatureStore> store;
  if (!o.store.empty()) store = std::make_unique<FeatureStore>(o.store);
  NavEnvOptions eo;
  eo.max_steps = o.max_steps;
  eo.threads = o.threads;
  NavEnv env(o.connectivity, scans, store.get(), eo);

  FollowerConfig cfg = o.model;
  cfg.vocab = int(vocab.size());
  cfg.feature_dim = env.feature_dim();
  cfg.store_dim = env.feature_dim() - 128;
  FollowerCheckpoint info;
  torch::manual_seed(o.seed);
  Follower model = o.resume.empty() ? Follower(cfg) : load_follower(o.resume, &info, device);
  if (!o.resume.empty() && (info.vocab != vocab.words() || info.config.feature_dim != cfg.feature_dim))
    throw InputError(o.resume, "config", "the checkpoint was trained with another vocabulary or feature size");
  model->to(device);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(o.lr));
  int64_t start = 0;
  double best_sr = -1, best_spl = -1;
  if (!o.resume.empty()) {
    restore_adam_state(ShardReader(o.resume), *model, opt);
    start = info.iteration;
    best_sr = info.best_sr;
    best_spl = info.best_spl;
  }
  fs::create_directories(o.output_dir);
  write_file_atomic(o.output_dir + "/vocab.txt", vocab.to_text());
  const std::string log_path = o.output_dir + "/train_log.tsv";
  std::string log = resumed_training_log(log_path, "iteration\ttrain_loss\tval_sr\tval_spl\tseconds\n", start);
  const nlohmann::ordered_json extra = {{"train", o.train_file}, {"aug", o.aug_files}, {"val", o.val_file},
                                        {"store", o.store}, {"feedback", o.feedback}, {"batch", o.batch},
                                        {"lr", o.lr}, {"clip", o.clip}, {"max_steps", o.max_steps}, {"seed", o.seed}};

  // Batch i of epoch e: a seeded permutation of the episodes, so a resumed run draws the same.
  const int64_t per_epoch = std::max<int64_t>(1, int64_t(train.size()) / o.batch);
  std::vector<size_t> order;
  int64_t order_epoch = -1;
  StepInputs in;
  const double t0 = now_seconds();
  double loss_acc = 0;
  int64_t loss_n = 0;
  for (int64_t it = start; it < o.iterations; ++it) {
    const int64_t epoch = it / per_epoch;
    if (epoch != order_epoch) {
      order.resize(train.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      Rng rng(hash_combine(o.seed, uint64_t(epoch)));
      for (size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng.below(i + 1)]);
      order_epoch = epoch;
    }
    std::vector<const FollowerEpisode*> part;
    for (int64_t k = 0; k < o.batch; ++k)
      part.push_back(&train[order[size_t(((it % per_epoch) * o.batch + k) % int64_t(order.size()))]]);
    model->train();
    env.reset(nav_of(part));
    auto [words, lengths] = word_batch(part, device);
    FollowerState state;
    FollowerContext ctx = model->encode(words, lengths, &state);
    torch::Tensor angles = torch::zeros({o.batch, 128}, torch::TensorOptions().device(device));
    torch::Tensor loss = torch::zeros({}, torch::TensorOptions().device(device));
    int64_t counted = 0;
    std::vector<int> actions(part.size());
    std::vector<int64_t> targets(part.size());
    while (!env.all_done()) {
      in.fill(env, device);
      auto logits = model->step(ctx, angles, in.views_t, in.cands_t, in.valid_t, &state);
      int64_t live = 0;
      for (size_t b = 0; b < part.size(); ++b) {
        targets[b] = env.done(b) ? -100 : env.teacher_action(b);
        live += !env.done(b);
      }
      auto target = torch::from_blob(targets.data(), {int64_t(targets.size())}, torch::kLong).to(device, false, true);
      loss = loss + torch::nn::functional::cross_entropy(
                        logits, target, torch::nn::functional::CrossEntropyFuncOptions().ignore_index(-100).reduction(torch::kSum));
      counted += live;
      if (o.feedback == "teacher") {
        for (size_t b = 0; b < part.size(); ++b) actions[b] = env.done(b) ? 0 : int(targets[b]);
      } else {
        auto drawn = torch::multinomial(torch::softmax(logits.detach(), 1), 1).squeeze(1).to(torch::kCPU);
        for (size_t b = 0; b < part.size(); ++b) actions[b] = int(drawn[int64_t(b)].item<int64_t>());
      }
      angles = in.chosen_angles(actions, env.feature_dim(), env.max_candidates(), device);
      env.step(actions);
    }
    loss = loss / double(std::max<int64_t>(1, counted));
    opt.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(model->parameters(), o.clip);
    opt.step();
    loss_acc += loss.item<double>();
    ++loss_n;
    const int64_t done = it + 1;
    if (done % o.log_every == 0)
      std::fprintf(stderr, "train-follower: iteration %lld: loss %.4f (%.1f s)\n", (long long)done, loss_acc / loss_n,
                   now_seconds() - t0);
    if (done % o.val_every == 0 || done == o.iterations) {
      double sr = -1, spl = -1;
      if (!val.empty()) {
        const NavScores s = score_rollouts(env, val, rollout(&model, env, val, Policy::kGreedy, o.batch, device, o.seed));
        sr = s.mean.sr;
        spl = s.mean.spl;
      }
      char row[256];
      std::snprintf(row, sizeof row, "%lld\t%.6f\t%.6f\t%.6f\t%.1f\n", (long long)done, loss_acc / std::max<int64_t>(1, loss_n),
                    sr, spl, now_seconds() - t0);
      log += row;
      if (!val.empty())
        std::fprintf(stderr, "train-follower: iteration %lld: validation SR %.4f SPL %.4f\n", (long long)done, sr, spl);
      loss_acc = 0;
      loss_n = 0;
      const bool better = sr > best_sr || (sr == best_sr && spl > best_spl);
      if (better) {
        best_sr = sr;
        best_spl = spl;
      }
      FollowerCheckpoint ci{cfg, vocab.words(), done, best_sr, best_spl, extra};
      if (better) save_follower(o.output_dir + "/best.safetensors", model, ci, nullptr);
      save_follower(o.output_dir + "/last.safetensors", model, ci, &opt);
      write_file_atomic(log_path, log);
    }
  }
  return best_sr;
}

}  // namespace navforge
