#include "navforge/follower/training.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "navforge/features/orientation.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/half.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/random.h"
#include "navforge/formats/sha256.h"
#include "navforge/nn/torch_io.h"
#include "navforge/nn/training_loop.h"
#include "navforge/corpus/pretrain_reader.h"
#include "navforge/pretrain/training.h"
#include "navforge/sampler/geometry.h"

namespace navforge {
namespace fs = std::filesystem;

namespace {
const char* kSchema = "navforge.follower";
constexpr int kSchemaVersion = 3;  // 2: the language input (config.language), the critic; 3: adam_steps as integers

// Every instruction of an R2R-format file, its words by `encode` (padded ids; pad_id dropped).
template <class Encode>
std::vector<FollowerEpisode> episodes_of(const std::string& file, Encode encode, int32_t pad_id) {
  std::vector<FollowerEpisode> out;
  for (const R2RPath& p : read_r2r(file))
    for (size_t j = 0; j < p.instructions.size(); ++j) {
      FollowerEpisode e;
      e.instr_id = instruction_id(p.path_id, j);
      e.nav = {p.scan, p.path.front(), p.path.back(), p.heading};
      for (int32_t id : encode(p.instructions[j]))
        if (id != pad_id) e.words.push_back(id);
      e.gold = p.path;
      out.push_back(std::move(e));
    }
  if (out.empty()) throw InputError(file, "", "holds no instructions");
  return out;
}
}  // namespace

std::vector<FollowerEpisode> load_episodes(const std::string& file, const R2RVocab& vocab, size_t max_length) {
  return episodes_of(file, [&](const std::string& t) { return vocab.encode(t, max_length); }, R2RVocab::kPad);
}

std::vector<FollowerEpisode> load_episodes(const std::string& file, const WordPiece& vocab, size_t max_length) {
  return episodes_of(
      file, [&](const std::string& t) { return encode_instruction(vocab, t, /*split_sentences=*/true, int(max_length)); },
      vocab.pad_id());
}

WordFeatures::WordFeatures(const std::string& file) : reader_(file) {
  if (reader_.metadata("schema") != "navforge.instruction_features")
    throw InputError(file, "schema", "is not an `encode` output (navforge.instruction_features)");
  if (reader_.metadata("schema_version") != "1")
    throw InputError(file, "schema_version", "'" + reader_.metadata("schema_version") + "' is not 1");
  features_ = &reader_.tensor("features");
  const TensorView& lengths = reader_.tensor("num_tokens");
  const TensorView& ids = reader_.tensor("instr_ids");
  if (features_->shape.size() != 3 || (features_->dtype != DType::F16 && features_->dtype != DType::F32))
    throw InputError(file, "features", "must be F16 or F32 [n, L, H]");
  rows_ = features_->shape[0];
  max_length_ = features_->shape[1];
  dim_ = int(features_->shape[2]);
  if (lengths.dtype != DType::I32 || lengths.shape != std::vector<int64_t>{rows_})
    throw InputError(file, "num_tokens", "must be I32 [n] with n the features' rows");
  if (ids.dtype != DType::U8 || ids.shape.size() != 2 || ids.shape[0] != rows_)
    throw InputError(file, "instr_ids", "must be U8 [n, width]");
  for (int32_t n : lengths.as<int32_t>()) {
    if (n < 1 || n > max_length_)
      throw InputError(file, "num_tokens", "row " + std::to_string(lengths_.size()) + " has " + std::to_string(n) +
                                               " tokens, outside 1.." + std::to_string(max_length_));
    lengths_.push_back(n);
  }
  const size_t width = size_t(ids.shape[1]);
  for (int64_t i = 0; i < rows_; ++i) {
    const char* row = reinterpret_cast<const char*>(ids.row(i));
    ids_.emplace_back(row, strnlen(row, width));
  }
}

void WordFeatures::copy_row(int64_t row, float* out) const {
  const size_t n = size_t(lengths_[size_t(row)]) * size_t(dim_);
  if (features_->dtype == DType::F16) half_to_float(reinterpret_cast<const uint16_t*>(features_->row(row)), out, n);
  else std::memcpy(out, features_->row(row), n * 4);
}

void attach_word_features(std::vector<FollowerEpisode>& episodes, size_t first, const WordFeatures& f) {
  const size_t n = episodes.size() - first;
  if (int64_t(n) != f.rows())
    throw InputError(f.path(), "instr_ids", "holds " + std::to_string(f.rows()) + " instructions, the file it pairs with " +
                                                std::to_string(n) + " (encode that file alone)");
  for (size_t i = 0; i < n; ++i) {
    FollowerEpisode& e = episodes[first + i];
    if (f.instr_id(int64_t(i)) != e.instr_id)
      throw InputError(f.path(), "instr_ids", "row " + std::to_string(i) + " is '" + f.instr_id(int64_t(i)) +
                                                  "', the instructions' is '" + e.instr_id + "'");
    e.word_features = &f;
    e.feature_row = int64_t(i);
  }
}

std::vector<std::string> scans_of(const std::vector<FollowerEpisode>& episodes) {
  std::set<std::string> s;
  for (auto& e : episodes) s.insert(e.nav.scan);
  return {s.begin(), s.end()};
}

void save_follower(const std::string& path, Follower& model, const FollowerCheckpoint& info, torch::optim::Adam* opt) {
  ShardWriter w;
  add_parameters(w, *model);
  if (opt) add_optimizer_state(w, *model, *opt);
  set_checkpoint_header(w, kSchema, kSchemaVersion, {info.config.to_json(), info.vocab, info.iteration, info.extra});
  w.set_metadata("best", nlohmann::json({{"sr", info.best_sr}, {"spl", info.best_spl}}).dump());
  w.write(path);
}

Follower load_follower(const std::string& path, FollowerCheckpoint* info, torch::Device device) {
  ShardReader r(path);
  const CheckpointHeader h = read_checkpoint_header(r, kSchema, 2, kSchemaVersion, "follower");
  try {
    info->config = FollowerConfig::from_json(h.config);
    const auto best = parse_json_text(r.metadata("best"), r.path());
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

std::vector<FollowerEpisode> episodes_for(const FollowerCheckpoint& info, const std::string& file,
                                          const WordFeatures* features) {
  const FollowerConfig& c = info.config;
  if (c.language == FollowerLanguage::kPrevalent) return load_episodes(file, WordPiece(info.vocab, "the checkpoint's vocab"));
  std::vector<FollowerEpisode> out = load_episodes(file, R2RVocab(info.vocab));
  if (c.language == FollowerLanguage::kFeatures) {
    if (!features) throw InputError(file, "", "a feature-based follower needs the file's word features (encode)");
    if (features->dim() != c.language_dim)
      throw InputError(features->path(), "features", "are of size " + std::to_string(features->dim()) +
                                                         ", the follower reads " + std::to_string(c.language_dim));
    attach_word_features(out, 0, *features);
  }
  return out;
}

bool policy_from_name(const std::string& name, Policy* out) {
  if (name == "greedy") *out = Policy::kGreedy;
  else if (name == "random") *out = Policy::kRandom;
  else if (name == "shortest") *out = Policy::kShortest;
  else return false;
  return true;
}

namespace {
// One batch's observations as tensors. They are written straight into new CPU tensors (new each
// step: autograd keeps a step's inputs for the backward pass) and copied once to another device.
struct StepInputs {
  torch::Tensor views_t, cands_t, valid_t;
  torch::Tensor host_cands;  // the candidates on the CPU, for chosen_angles
  void fill(const NavEnv& env, torch::Device device) {
    const int64_t B = int64_t(env.size()), F = env.feature_dim(), K = env.max_candidates();
    torch::Tensor views = torch::empty({B, kNumViews, F});
    host_cands = torch::zeros({B, K + 1, F});  // slot 0 (STOP) and the unused slots stay 0
    torch::Tensor valid = torch::zeros({B, K + 1}, torch::kBool);
    float* v = views.data_ptr<float>();
    float* c = host_cands.data_ptr<float>();
    bool* ok = valid.data_ptr<bool>();
    for (int64_t b = 0; b < B; ++b) {
      env.observe(size_t(b), v + b * kNumViews * F, c + (b * (K + 1) + 1) * F);
      ok[b * (K + 1)] = true;  // STOP
      const int n = env.done(size_t(b)) ? int(K) : env.num_candidates(size_t(b));
      for (int k = 1; k <= n; ++k) ok[b * (K + 1) + k] = true;
    }
    views_t = views.to(device);
    cands_t = host_cands.to(device);
    valid_t = valid.to(device);
  }
  // The angle feature (last 128 dims) of each environment's chosen candidate; zeros for STOP.
  torch::Tensor chosen_angles(const std::vector<int>& actions, int64_t F, int64_t K, torch::Device device) const {
    const int64_t B = int64_t(actions.size());
    torch::Tensor out = torch::zeros({B, kOrientationDim});
    float* o = out.data_ptr<float>();
    const float* c = host_cands.data_ptr<float>();
    for (int64_t b = 0; b < B; ++b)
      if (actions[size_t(b)] > 0)
        std::memcpy(o + b * kOrientationDim, c + (b * (K + 1) + actions[size_t(b)]) * F + (F - kOrientationDim),
                    kOrientationDim * sizeof(float));
    return out.to(device);
  }
};

// The batch's encoder input: words [B, L] (PAD 0), lengths [B] (CPU) and, for episodes with
// word features, those [B, L, H] (zeros past each instruction's tokens).
struct WordBatch {
  torch::Tensor words, lengths, features;
};
WordBatch word_batch(const std::vector<const FollowerEpisode*>& eps, torch::Device device) {
  const int64_t B = int64_t(eps.size());
  const bool featured = eps[0]->word_features != nullptr;
  std::vector<int64_t> n(eps.size());
  for (size_t b = 0; b < eps.size(); ++b)
    n[b] = featured ? eps[b]->word_features->num_tokens(eps[b]->feature_row) : int64_t(eps[b]->words.size());
  const int64_t L = std::max<int64_t>(1, *std::max_element(n.begin(), n.end()));
  WordBatch out;
  out.words = torch::zeros({B, L}, torch::kLong);
  out.lengths = torch::zeros({B}, torch::kLong);
  if (featured) out.features = torch::zeros({B, L, eps[0]->word_features->dim()});
  for (size_t b = 0; b < eps.size(); ++b) {
    if (featured) eps[b]->word_features->copy_row(eps[b]->feature_row, out.features[int64_t(b)].data_ptr<float>());
    else std::memcpy(out.words[int64_t(b)].data_ptr<int64_t>(), eps[b]->words.data(), eps[b]->words.size() * 8);
    out.lengths[int64_t(b)] = std::max<int64_t>(1, n[b]);
  }
  out.words = out.words.to(device);
  if (featured) out.features = out.features.to(device);
  return out;
}

FollowerContext encode_batch(Follower& model, const std::vector<const FollowerEpisode*>& eps, torch::Device device,
                             FollowerState* state) {
  WordBatch w = word_batch(eps, device);
  return model->encode(w.words, w.lengths, state, w.features);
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
      ctx = encode_batch(*model, part, device, &state);
      angles = torch::zeros({int64_t(part.size()), kOrientationDim}, torch::TensorOptions().device(device));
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

std::vector<Trajectory> submission(const NavEnv& env, const std::vector<FollowerEpisode>& episodes,
                                   const std::vector<std::vector<RolloutPoint>>& rollouts) {
  std::vector<Trajectory> out(episodes.size());
  for (size_t i = 0; i < episodes.size(); ++i) {
    const HouseGraph& g = env.graph_of(episodes[i].nav.scan);
    out[i].instr_id = episodes[i].instr_id;
    for (const RolloutPoint& p : rollouts[i]) out[i].points.push_back({g.id(p.viewpoint), p.heading, p.elevation});
  }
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

float a2c_reward(bool stopped, double before, double after) {
  if (stopped) return after < kSuccessDistance ? 2.0f : -2.0f;
  return after < before ? 1.0f : after > before ? -1.0f : 0.0f;
}

std::vector<std::vector<float>> discounted_returns(const std::vector<std::vector<float>>& rewards,
                                                   std::vector<float> R, double gamma) {
  std::vector<std::vector<float>> out(rewards.size());
  for (size_t t = rewards.size(); t-- > 0;) {
    if (rewards[t].size() != R.size()) throw std::logic_error("discounted_returns: ragged rewards");
    for (size_t b = 0; b < R.size(); ++b) R[b] = R[b] * float(gamma) + rewards[t][b];
    out[t] = R;
  }
  return out;
}

namespace {
using Batch = std::vector<const FollowerEpisode*>;

// --aug-mixing first's aug iterations: the option's, or half of the run's.
int64_t aug_iterations_of(const FollowerTrainOptions& o) {
  return o.aug_mixing != "first" ? 0 : o.aug_iterations > 0 ? o.aug_iterations : o.iterations / 2;
}

// Imitation of the shortest-path teacher: the cross-entropy of the logits against the teacher's
// action at every live step, summed and divided by the batch size (EnvDrop's `ml_loss / batch_size`:
// a sum over each episode's steps, so that beside A2C, which is a mean over steps, the imitation
// keeps EnvDrop's weight). The action taken is the teacher's (teacher forcing) or drawn from the
// policy (student forcing); the label is recomputed wherever the agent is.
torch::Tensor imitation_loss(Follower& model, NavEnv& env, const Batch& part, bool teacher_forcing,
                             torch::Device device, StepInputs& in) {
  env.reset(nav_of(part));
  FollowerState state;
  FollowerContext ctx = encode_batch(model, part, device, &state);
  torch::Tensor angles = torch::zeros({int64_t(part.size()), kOrientationDim}, torch::TensorOptions().device(device));
  torch::Tensor loss = torch::zeros({}, torch::TensorOptions().device(device));
  std::vector<int> actions(part.size());
  std::vector<int64_t> targets(part.size());
  while (!env.all_done()) {
    in.fill(env, device);
    auto logits = model->step(ctx, angles, in.views_t, in.cands_t, in.valid_t, &state);
    for (size_t b = 0; b < part.size(); ++b) {
      targets[b] = env.done(b) ? -100 : env.teacher_action(b);
    }
    auto target = torch::from_blob(targets.data(), {int64_t(targets.size())}, torch::kLong).to(device, false, true);
    loss = loss + torch::nn::functional::cross_entropy(
                      logits, target, torch::nn::functional::CrossEntropyFuncOptions().ignore_index(-100).reduction(torch::kSum));
    if (teacher_forcing) {
      for (size_t b = 0; b < part.size(); ++b) actions[b] = env.done(b) ? 0 : int(targets[b]);
    } else {
      auto drawn = torch::multinomial(torch::softmax(logits.detach(), 1), 1).squeeze(1).to(torch::kCPU);
      for (size_t b = 0; b < part.size(); ++b) actions[b] = int(drawn[int64_t(b)].item<int64_t>());
    }
    angles = in.chosen_angles(actions, env.feature_dim(), env.max_candidates(), device);
    env.step(actions);
  }
  return loss / double(part.size());
}

// EnvDrop's A2C on one sampled rollout. Reward per live step: moving, +1 if the distance to the
// goal fell, -1 if it rose (0 if unchanged); STOP, +2 within 3 m of the goal, else -2. Returns
// R_t = r_t + γ R_{t+1}, bootstrapped by the critic's (detached) value where the episode was cut
// rather than stopped. Loss per live step: -log π(a_t) (R_t - V_t) [advantage detached]
// + ½ (R_t - V_t)² - entropy_weight · H(π_t), averaged over the live steps.
torch::Tensor a2c_loss(Follower& model, NavEnv& env, const Batch& part, const FollowerTrainOptions& o,
                       torch::Device device, StepInputs& in) {
  const size_t B = part.size();
  env.reset(nav_of(part));
  FollowerState state;
  FollowerContext ctx = encode_batch(model, part, device, &state);
  torch::Tensor angles = torch::zeros({int64_t(B), kOrientationDim}, torch::TensorOptions().device(device));
  std::vector<torch::Tensor> log_probs, entropies, values;
  std::vector<std::vector<float>> rewards, masks;
  std::vector<double> last_distance(B);
  std::vector<char> stopped(B, 0);
  std::vector<int> actions(B);
  for (size_t b = 0; b < B; ++b) last_distance[b] = env.distance_to_goal(b);
  while (!env.all_done()) {
    in.fill(env, device);
    auto logits = model->step(ctx, angles, in.views_t, in.cands_t, in.valid_t, &state);
    auto logp = torch::log_softmax(logits, 1);
    auto p = logp.exp();
    auto drawn = torch::multinomial(p.detach(), 1);
    log_probs.push_back(logp.gather(1, drawn).squeeze(1));
    entropies.push_back(-(p * logp.masked_fill(in.valid_t.logical_not(), 0.0)).sum(1));
    values.push_back(model->value(state));
    auto drawn_cpu = drawn.squeeze(1).to(torch::kCPU);
    std::vector<float> mask(B), reward(B, 0.0f);
    for (size_t b = 0; b < B; ++b) {
      mask[b] = env.done(b) ? 0.0f : 1.0f;
      actions[b] = int(drawn_cpu[int64_t(b)].item<int64_t>());
    }
    angles = in.chosen_angles(actions, env.feature_dim(), env.max_candidates(), device);
    env.step(actions);
    for (size_t b = 0; b < B; ++b) {
      if (mask[b] == 0) continue;
      const double d = env.distance_to_goal(b);
      stopped[b] = actions[b] == 0;
      reward[b] = a2c_reward(stopped[b], last_distance[b], d);
      last_distance[b] = d;
    }
    masks.push_back(std::move(mask));
    rewards.push_back(std::move(reward));
  }
  // The bootstrap: each cut episode's value at its last live step.
  std::vector<float> bootstrap(B, 0.0f);
  {
    torch::Tensor v_all = torch::stack(values).detach().to(torch::kCPU);  // [T, B]
    for (size_t b = 0; b < B; ++b) {
      if (stopped[b]) continue;
      for (size_t t = masks.size(); t-- > 0;)
        if (masks[t][b] > 0) {
          bootstrap[b] = v_all[int64_t(t)][int64_t(b)].item<float>();
          break;
        }
    }
  }
  std::vector<std::vector<float>> returns = discounted_returns(rewards, bootstrap, o.gamma);
  torch::Tensor loss = torch::zeros({}, torch::TensorOptions().device(device));
  double total = 0;
  for (size_t t = masks.size(); t-- > 0;) {
    auto r = torch::from_blob(returns[t].data(), {int64_t(B)}, torch::kFloat).to(device, false, true);
    auto m = torch::from_blob(masks[t].data(), {int64_t(B)}, torch::kFloat).to(device, false, true);
    auto advantage = (r - values[t]).detach();
    loss = loss + (-log_probs[t] * advantage * m).sum() + 0.5 * ((r - values[t]).pow(2) * m).sum() -
           o.entropy_weight * (entropies[t] * m).sum();
    for (float x : masks[t]) total += x;
  }
  return loss / std::max(1.0, total);
}

// The follower's step (a batch of an epoch's seeded order: imitation, and A2C beside it under
// EnvDrop's feedback), its validation (greedy rollouts: SR, then SPL, pick the best) and
// checkpoints, for run_training.
struct FollowerTrainer : Trainer {
  FollowerTrainer(const FollowerTrainOptions& o, NavEnv& env, const std::vector<FollowerEpisode>& train, size_t human,
                  const std::vector<FollowerEpisode>& val, const FollowerConfig& cfg, const std::vector<std::string>& words,
                  Follower& model, torch::optim::Adam& opt, const nlohmann::ordered_json& extra, bool teacher_forcing,
                  bool with_a2c, torch::Device device)
      : o(o), env(env), train(train), val(val), cfg(cfg), words(words), model(model), opt(opt), extra(extra),
        teacher_forcing(teacher_forcing), with_a2c(with_a2c), device(device),
        batches(human, train.size() - human, o.batch, o.seed, o.aug_mixing, aug_iterations_of(o)) {}

  double step(int64_t it) override {
    Batch part;
    for (size_t i : batches.batch(it)) part.push_back(&train[i]);
    model->train();
    torch::Tensor loss = imitation_loss(model, env, part, teacher_forcing, device, in);
    if (with_a2c) loss = o.ml_weight * loss + a2c_loss(model, env, part, o, device, in);
    return optimizer_step(opt, *model, loss, o.clip);
  }
  std::string train_columns(double mean_loss) override { return fixed(mean_loss, 6); }
  Validation validate(int64_t) override {
    double sr = -1, spl = -1;
    Validation v;
    if (!val.empty()) {
      const NavScores s = score_rollouts(env, val, rollout(&model, env, val, Policy::kGreedy, o.batch, device, o.seed));
      sr = s.mean.sr;
      spl = s.mean.spl;
      v.shown = "validation SR " + fixed(sr, 4) + " SPL " + fixed(spl, 4);
    }
    v.columns = fixed(sr, 6) + "\t" + fixed(spl, 6);
    v.best = sr > best_sr || (sr == best_sr && spl > best_spl);
    if (v.best) {
      best_sr = sr;
      best_spl = spl;
    }
    return v;
  }
  void save(int64_t done, bool best) override {
    const FollowerCheckpoint ci{cfg, words, done, best_sr, best_spl, extra};
    if (best) save_follower(o.output_dir + "/best.safetensors", model, ci, nullptr);
    save_follower(o.output_dir + "/last.safetensors", model, ci, &opt);
  }

  const FollowerTrainOptions& o;
  NavEnv& env;
  const std::vector<FollowerEpisode> &train, &val;
  const FollowerConfig& cfg;
  const std::vector<std::string>& words;
  Follower& model;
  torch::optim::Adam& opt;
  const nlohmann::ordered_json& extra;
  const bool teacher_forcing, with_a2c;
  const torch::Device device;
  FollowerBatches batches;  // epoch orders drawn from (seed, epoch): a resumed run draws the same
  StepInputs in;
  double best_sr = -1, best_spl = -1;
};
}  // namespace

namespace {

void check_follower_options(const FollowerTrainOptions& o) {
  require_positive("batch", o.batch);
  require_positive("iterations", o.iterations);
  require_positive("val_every", o.val_every);
  require_positive("log_every", o.log_every);
  require_positive("lr", o.lr);
  require_positive("max_steps", o.max_steps);
  if (o.aug_mixing != "pool" && o.aug_mixing != "alternate" && o.aug_mixing != "first")
    throw OptionError("aug_mixing", "'" + o.aug_mixing + "' is not pool, alternate or first");
  if (o.aug_mixing != "pool" && o.aug_files.empty()) throw OptionError("aug_mixing", o.aug_mixing + " needs --aug");
  if (o.aug_iterations < 0 || o.aug_iterations >= o.iterations)
    throw OptionError("aug_iterations", "must be in [0, iterations) (0: half of them)");
  if (o.aug_iterations > 0 && o.aug_mixing != "first") throw OptionError("aug_iterations", "needs --aug-mixing first");
  if (o.feedback != "teacher" && o.feedback != "sample" && o.feedback != "student")
    throw OptionError("feedback", "'" + o.feedback + "' is not sample, teacher or student");
  if (o.model.hidden < 2 || o.model.hidden % 2) throw OptionError("hidden", "must be an even number of at least 2");
  if (!(o.ml_weight >= 0)) throw OptionError("ml_weight", "must be >= 0");
  if (!(o.entropy_weight >= 0)) throw OptionError("entropy_weight", "must be >= 0");
  if (!(o.gamma >= 0 && o.gamma <= 1)) throw OptionError("gamma", "must be in [0, 1]");
  const bool featured = o.model.language == FollowerLanguage::kFeatures, bert = o.model.language == FollowerLanguage::kPrevalent;
  if (featured && (o.train_features.empty() || o.aug_features.size() != o.aug_files.size() ||
                   (!o.val_file.empty() && o.val_features.empty())))
    throw OptionError("train_features", "language features needs the word features of the training file, of each "
                                        "augmentation file (aug_features, in order) and of the validation file (val_features)");
  if (bert && o.bert_vocab.empty()) throw OptionError("bert_vocab", "language prevalent tokenizes with BERT's vocabulary");
  if (bert && o.resume.empty() && o.prevalent_checkpoint.empty())
    throw OptionError("prevalent", "language prevalent starts from a pretrain checkpoint");

}

// The words and the episodes: BERT's WordPiece for the PREVALENT encoder, else EnvDrop's
// vocabulary; the training episodes (then --aug's, in order), the validation ones, and each
// file's word features under --language features.
struct FollowerData {
  std::unique_ptr<R2RVocab> vocab;
  std::unique_ptr<WordPiece> wordpiece;
  std::vector<std::string> words;
  std::vector<std::unique_ptr<WordFeatures>> word_features;
  std::vector<FollowerEpisode> train, val;
  size_t human = 0;  // train's first `human` episodes are --train's, the rest --aug's
};

FollowerData load_follower_data(const FollowerTrainOptions& o) {
  const bool featured = o.model.language == FollowerLanguage::kFeatures, bert = o.model.language == FollowerLanguage::kPrevalent;
  // The words: BERT's WordPiece for the PREVALENT encoder; else EnvDrop's vocabulary, from a file
  // or built from the training instructions.
  std::vector<std::string> texts;
  if (!bert && o.vocab_file.empty())
    for (auto& p : read_r2r(o.train_file)) texts.insert(texts.end(), p.instructions.begin(), p.instructions.end());
  FollowerData d;
  if (bert) d.wordpiece = std::make_unique<WordPiece>(WordPiece::read(o.bert_vocab));
  else d.vocab = std::make_unique<R2RVocab>(o.vocab_file.empty() ? R2RVocab::build(texts, o.min_count) : R2RVocab::read(o.vocab_file));
  d.words = bert ? d.wordpiece->tokens() : d.vocab->words();
  auto load = [&](const std::string& f) { return bert ? load_episodes(f, *d.wordpiece) : load_episodes(f, *d.vocab); };
  auto attach = [&](std::vector<FollowerEpisode>& eps, size_t first, const std::string& f) {
    d.word_features.push_back(std::make_unique<WordFeatures>(f));
    if (d.word_features.back()->dim() != d.word_features.front()->dim())
      throw InputError(f, "features", "are of another size than " + d.word_features.front()->path() + "'s");
    attach_word_features(eps, first, *d.word_features.back());
  };
  d.train = load(o.train_file);
  if (featured) attach(d.train, 0, o.train_features);
  d.human = d.train.size();
  for (size_t i = 0; i < o.aug_files.size(); ++i) {
    const size_t first = d.train.size();
    for (auto& e : load(o.aug_files[i])) d.train.push_back(std::move(e));
    if (featured) attach(d.train, first, o.aug_features[i]);
  }
  if (!o.val_file.empty()) {
    d.val = load(o.val_file);
    if (featured) attach(d.val, 0, o.val_features);
    if (o.val_episodes > 0 && size_t(o.val_episodes) < d.val.size()) d.val.resize(size_t(o.val_episodes));
  }
  return d;
}

}  // namespace

FollowerBatches::FollowerBatches(size_t human, size_t aug, int64_t batch, uint64_t seed, const std::string& mixing,
                                 int64_t aug_iterations)
    : human_(human),
      mixing_(aug == 0                 ? Mixing::kPool
              : mixing == "alternate" ? Mixing::kAlternate
              : mixing == "first"     ? Mixing::kFirst
                                      : Mixing::kPool),
      aug_iterations_(aug_iterations),
      all_(human + aug, batch, seed, EpochBatches::Short::kWrap),
      human_batches_(human, batch, seed, EpochBatches::Short::kWrap),
      aug_batches_(aug, batch, hash_combine(seed, 0x617567 /* "aug" */), EpochBatches::Short::kWrap) {}

std::vector<size_t> FollowerBatches::aug_batch(int64_t k) {
  std::vector<size_t> b = aug_batches_.batch(k);
  for (size_t& i : b) i += human_;
  return b;
}

std::vector<size_t> FollowerBatches::batch(int64_t it) {
  switch (mixing_) {
    case Mixing::kFirst: return it < aug_iterations_ ? aug_batch(it) : human_batches_.batch(it - aug_iterations_);
    case Mixing::kAlternate: return it % 2 == 0 ? human_batches_.batch(it / 2) : aug_batch(it / 2);
    case Mixing::kPool: break;
  }
  return all_.batch(it);
}

double train_follower(const FollowerTrainOptions& o) {
  set_torch_threads(o.threads);
  const torch::Device device = parse_device(o.device);
  check_follower_options(o);
  const bool teacher_forcing = o.feedback != "student", with_a2c = o.a2c || o.feedback == "sample";
  const FollowerLanguage language = o.model.language;
  const bool featured = language == FollowerLanguage::kFeatures, bert = language == FollowerLanguage::kPrevalent;
  const FollowerData data = load_follower_data(o);
  const std::vector<FollowerEpisode>& train = data.train;
  const std::vector<FollowerEpisode>& val = data.val;
  const std::vector<std::string>& words = data.words;
  const std::vector<std::unique_ptr<WordFeatures>>& word_features = data.word_features;
  const R2RVocab* vocab = data.vocab.get();
  std::vector<std::string> scans = scans_of(train);
  for (auto& s : scans_of(val)) scans.push_back(s);
  std::sort(scans.begin(), scans.end());
  scans.erase(std::unique(scans.begin(), scans.end()), scans.end());
  std::unique_ptr<FeatureStore> store;
  if (!o.store.empty()) store = std::make_unique<FeatureStore>(o.store);
  NavEnvOptions eo;
  eo.max_steps = o.max_steps;
  eo.threads = o.threads;
  eo.blind = o.blind;
  NavEnv env(o.connectivity, scans, store.get(), eo);

  FollowerConfig cfg = o.model;
  cfg.vocab = int(words.size());
  cfg.feature_dim = env.feature_dim();
  cfg.store_dim = env.feature_dim() - kOrientationDim;
  if (featured) cfg.language_dim = word_features.front()->dim();
  std::unique_ptr<Prevalent> pretrained;
  std::string prevalent_sha;
  if (bert && o.resume.empty()) {
    PrevalentCheckpoint pc;
    pretrained = std::make_unique<Prevalent>(load_prevalent(o.prevalent_checkpoint, &pc));
    if (pc.config.vocab != cfg.vocab)
      throw InputError(o.bert_vocab, "", "has " + std::to_string(cfg.vocab) + " tokens, the PREVALENT checkpoint " +
                                             std::to_string(pc.config.vocab));
    cfg.prevalent = pc.config.to_json();
    cfg.language_dim = pc.config.hidden;
    prevalent_sha = sha256_file(o.prevalent_checkpoint);
  }
  FollowerCheckpoint info;
  torch::manual_seed(o.seed);
  Follower model = o.resume.empty() ? Follower(cfg) : load_follower(o.resume, &info, device);
  if (!o.resume.empty()) {
    if (info.vocab != words || info.config.feature_dim != cfg.feature_dim || info.config.language != language ||
        (featured && info.config.language_dim != cfg.language_dim))
      throw InputError(o.resume, "config", "the checkpoint was trained with another language input, vocabulary or feature size");
    cfg = info.config;
  }
  if (pretrained) {  // the follower's encoder starts as the pre-trained one
    torch::NoGradGuard no_grad;
    auto into = model->prevalent()->named_parameters();
    for (auto& p : (*pretrained)->named_parameters()) into[p.key()].copy_(p.value());
  }
  model->to(device);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(o.lr));
  int64_t start = 0;
  double best_sr = -1, best_spl = -1;
  if (!o.resume.empty()) {
    restore_optimizer_state(ShardReader(o.resume), *model, opt);
    start = info.iteration;
    best_sr = info.best_sr;
    best_spl = info.best_spl;
  }
  fs::create_directories(o.output_dir);
  if (vocab) write_file_atomic(o.output_dir + "/vocab.txt", vocab->to_text());
  nlohmann::ordered_json extra = {{"train", o.train_file}, {"aug", o.aug_files}, {"aug_mixing", o.aug_mixing},
                                  {"aug_iterations", aug_iterations_of(o)}, {"val", o.val_file},
                                  {"store", o.store}, {"blind", o.blind}, {"feedback", o.feedback}, {"a2c", with_a2c},
                                  {"ml_weight", o.ml_weight}, {"gamma", o.gamma}, {"entropy_weight", o.entropy_weight},
                                  {"batch", o.batch}, {"lr", o.lr}, {"clip", o.clip}, {"max_steps", o.max_steps},
                                  {"seed", o.seed}};
  if (featured) extra["word_features"] = {o.train_features, o.aug_features, o.val_features};
  if (bert) extra["prevalent"] = {{"checkpoint", o.prevalent_checkpoint}, {"sha256", prevalent_sha}};
  if (bert && !o.resume.empty()) extra["prevalent"] = info.extra.value("prevalent", nlohmann::ordered_json());

  FollowerTrainer trainer{o, env, train, data.human, val, cfg, words, model, opt, extra, teacher_forcing, with_a2c, device};
  trainer.best_sr = best_sr;
  trainer.best_spl = best_spl;
  run_training("train-follower", "iteration", o.output_dir + "/train_log.tsv",
               "iteration\ttrain_loss\tval_sr\tval_spl\tseconds\n",
               {.start = start, .iterations = o.iterations, .val_every = o.val_every, .log_every = o.log_every}, trainer);
  return trainer.best_sr;
}

}  // namespace navforge
