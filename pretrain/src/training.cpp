#include "navforge/pretrain/training.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/half.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/sha256.h"
#include "navforge/formats/shard.h"
#include "navforge/nn/training_loop.h"

namespace fs = std::filesystem;

namespace navforge {

namespace {
constexpr const char* kSchema = "navforge.prevalent";
// Version 2 added the config's action_head; version 1 checkpoints (no action_head: the cls head)
// are read as they were.
constexpr int kSchemaVersion = 2;

// A batch vector as a tensor on the device (a copy) in its own dtype: the int64 inputs, and any
// column of PretrainBatch::triplets ([B] or [B, K]) a model is given.
template <class T>
torch::Tensor to_tensor(const std::vector<T>& v, std::vector<int64_t> shape, torch::Device d) {
  return torch::from_blob(const_cast<T*>(v.data()), shape, c10::CppTypeToScalarType<T>::value).clone().to(d);
}

// What one batch contributes to the losses and accuracies.
struct BatchResult {
  torch::Tensor loss;  // the training objective (MLM + action, or either alone)
  double loss_value = 0;  // its value, from the two losses read below (no second device sync)
  double mlm_loss = 0, action_loss = 0;
  int64_t masked = 0, mlm_correct = 0, samples = 0, action_correct = 0;
};

BatchResult run_batch(Prevalent& model, const PretrainBatch& b, torch::Device device, PretrainLoss loss) {
  const int64_t B = b.size, L = b.length;
  const torch::Tensor ids = to_tensor(b.input_ids, {B, L}, device);
  const torch::Tensor mask = to_tensor(b.attention_mask, {B, L}, device);
  const torch::Tensor labels = to_tensor(b.mlm_labels, {B * L}, device);
  const torch::Tensor action = to_tensor(b.teacher_action, {B}, device);
  const torch::Tensor visual =
      torch::from_blob(const_cast<float*>(b.visual.data()), {B, b.views, b.feature_dim}, torch::kFloat).to(device);
  const PrevalentOutput out = model->forward(ids, mask, visual);
  BatchResult r;
  r.samples = B;
  const torch::Tensor positions = torch::nonzero(labels >= 0).squeeze(1);
  r.masked = positions.size(0);
  torch::Tensor total = torch::zeros({}, visual.options());
  if (r.masked > 0) {
    const torch::Tensor logits = model->mlm_logits(out.language, positions);
    const torch::Tensor target = labels.index_select(0, positions);
    const torch::Tensor l = torch::nn::functional::cross_entropy(logits, target);
    r.mlm_loss = l.item<double>();
    r.mlm_correct = (logits.argmax(1) == target).sum().item<int64_t>();
    if (loss != PretrainLoss::kAction) {
      total = total + l;
      r.loss_value += r.mlm_loss;
    }
  }
  torch::Tensor logits;
  if (model->config().action_head == "cls") {
    logits = model->action_logits(out.pooled);
  } else {
    const int64_t K = b.max_candidates;
    const torch::Tensor view = to_tensor(b.candidate_view, {B, K}, device);
    const torch::Tensor angles =
        torch::from_blob(const_cast<float*>(b.candidate_angles.data()), {B, K, 4}, torch::kFloat).to(device);
    logits = model->candidate_logits(out, view, angles);
  }
  const torch::Tensor l = torch::nn::functional::cross_entropy(logits, action);
  r.action_loss = l.item<double>();
  r.action_correct = (logits.argmax(1) == action).sum().item<int64_t>();
  if (loss != PretrainLoss::kMlm) {
    total = total + l;
    r.loss_value += r.action_loss;
  }
  r.loss = total;
  return r;
}

void accumulate(PretrainMetrics* m, const BatchResult& r, double* mlm_sum, double* action_sum) {
  *mlm_sum += r.mlm_loss * double(r.masked);
  *action_sum += r.action_loss * double(r.samples);
  m->masked += r.masked;
  m->samples += r.samples;
  m->mlm_accuracy += double(r.mlm_correct);
  m->action_accuracy += double(r.action_correct);
}

void finish(PretrainMetrics* m, double mlm_sum, double action_sum, PretrainLoss loss) {
  m->mlm_loss = m->masked ? mlm_sum / double(m->masked) : 0;
  m->action_loss = m->samples ? action_sum / double(m->samples) : 0;
  m->mlm_accuracy = m->masked ? m->mlm_accuracy / double(m->masked) : 0;
  m->action_accuracy = m->samples ? m->action_accuracy / double(m->samples) : 0;
  m->loss = (loss != PretrainLoss::kAction ? m->mlm_loss : 0) + (loss != PretrainLoss::kMlm ? m->action_loss : 0);
}

}  // namespace

bool pretrain_loss_from_name(const std::string& name, PretrainLoss* out) {
  if (name == "both") *out = PretrainLoss::kBoth;
  else if (name == "mlm") *out = PretrainLoss::kMlm;
  else if (name == "action") *out = PretrainLoss::kAction;
  else return false;
  return true;
}

// ---- checkpoints -----------------------------------------------------------------------------

void save_prevalent(const std::string& path, Prevalent& model, const PrevalentCheckpoint& info,
                    torch::optim::AdamW* opt) {
  ShardWriter w;
  add_parameters(w, *model);
  if (opt) add_optimizer_state(w, *model, *opt);
  w.set_metadata("schema", kSchema);
  w.set_metadata("schema_version", std::to_string(kSchemaVersion));
  w.set_metadata("config", info.config.to_json().dump());
  w.set_metadata("step", std::to_string(info.step));
  w.set_metadata("epoch", std::to_string(info.epoch));
  w.set_metadata("position", std::to_string(info.position));
  w.set_metadata("best", fixed(info.best, 6));
  w.set_metadata("extra", info.extra.dump());
  w.write(path);
}

Prevalent load_prevalent(const std::string& path, PrevalentCheckpoint* info, torch::Device device) {
  ShardReader r(path);
  if (r.metadata("schema") != kSchema) throw InputError(path, "", "not a PREVALENT checkpoint (schema " + r.metadata("schema") + ")");
  const std::string version = r.metadata("schema_version");
  if (version != "1" && version != std::to_string(kSchemaVersion))
    throw InputError(path, "schema_version", "version " + r.metadata("schema_version") + " is not supported");
  PrevalentCheckpoint ci;
  try {
    ci.config = PrevalentConfig::from_json(parse_json_text(r.metadata("config"), r.path()));
    ci.step = std::stoll(r.metadata("step"));
    ci.epoch = std::stoll(r.metadata("epoch"));
    ci.position = std::stoll(r.metadata("position"));
    ci.best = std::stod(r.metadata("best"));
    ci.extra = parse_ordered_json_text(r.metadata("extra"), r.path(), "extra");
  } catch (const std::exception& e) {
    throw InputError(path, "metadata", std::string("unreadable checkpoint description: ") + e.what());
  }
  Prevalent model(ci.config);
  copy_parameters(r, *model);
  model->to(device);
  if (info) *info = ci;
  return model;
}


// ---- evaluation and training -----------------------------------------------------------------

PretrainMetrics evaluate(Prevalent& model, const PretrainReader& reader, int batch, int64_t max_batches,
                         torch::Device device) {
  torch::NoGradGuard ng;
  const bool was_training = model->is_training();
  model->eval();
  const std::vector<int64_t> order = reader.epoch_order(0);
  const int64_t n = (int64_t(order.size()) + batch - 1) / batch;
  const int64_t count = max_batches > 0 ? std::min(n, max_batches) : n;
  PretrainMetrics m;
  double mlm_sum = 0, action_sum = 0;
  PretrainBatch b;
  for (int64_t k = 0; k < count; ++k) {
    reader.batch(order, 0, k, batch, &b);
    accumulate(&m, run_batch(model, b, device, PretrainLoss::kBoth), &mlm_sum, &action_sum);
  }
  finish(&m, mlm_sum, action_sum, PretrainLoss::kBoth);
  model->train(was_training);
  return m;
}

namespace {

// PREVALENT's step (accumulate batches of the reader's epoch order, AdamW under a linear warmup
// and decay, clipping), its log columns (lr and the window's losses and accuracies), validation
// on the held-out shards (best: MLM + action accuracy) and checkpoints, for run_training.
class PretrainTrainer : public Trainer {
 public:
  PretrainTrainer(const PretrainOptions& o, const PretrainReader& reader, const PretrainReader* val, Prevalent& model,
                  torch::optim::AdamW& opt, PrevalentCheckpoint& info, torch::Device device)
      : o(o), reader(reader), val(val), model(model), opt(opt), info(info), device(device),
        warmup_steps(int64_t(std::llround(o.warmup * double(o.steps)))), per_epoch((reader.size() + o.batch - 1) / o.batch),
        order(reader.epoch_order(int(info.epoch))), params(model->parameters()) {}

  double step(int64_t) override {
    lr = lr_at(info.step);
    for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
    opt.zero_grad();
    double loss = 0;
    for (int a = 0; a < o.accumulate; ++a) {
      reader.batch(order, int(info.epoch), info.position, o.batch, &b);
      if (++info.position == per_epoch) {
        info.position = 0;
        order = reader.epoch_order(int(++info.epoch));
      }
      BatchResult r = run_batch(model, b, device, o.loss);
      (r.loss / double(o.accumulate)).backward();
      accumulate(&window, r, &mlm_sum, &action_sum);
      loss += r.loss_value / double(o.accumulate);
    }
    if (o.clip > 0) torch::nn::utils::clip_grad_norm_(params, o.clip);
    opt.step();
    ++info.step;
    return loss;
  }
  std::string progress() override {
    finish_window();
    char s[160];
    std::snprintf(s, sizeof s, "lr %.2e, MLM %.4f acc %.4f, action %.4f acc %.4f", lr, window.mlm_loss,
                  window.mlm_accuracy, window.action_loss, window.action_accuracy);
    return s;
  }
  std::string train_columns(double) override {
    finish_window();
    const std::string c = fixed(lr, 6) + "\t" + fixed(window.loss, 6) + "\t" + fixed(window.mlm_loss, 6) + "\t" +
                          fixed(window.mlm_accuracy, 6) + "\t" + fixed(window.action_loss, 6) + "\t" +
                          fixed(window.action_accuracy, 6);
    last_window = window;
    window = PretrainMetrics{};
    mlm_sum = action_sum = 0;
    finished = false;
    return c;
  }
  Validation validate(int64_t) override {
    Validation v;
    if (!val) return v;
    last_validation = evaluate(model, *val, o.batch, o.eval_batches, device);
    const PretrainMetrics& m = last_validation;
    v.columns = fixed(m.loss, 6) + "\t" + fixed(m.mlm_accuracy, 6) + "\t" + fixed(m.action_accuracy, 6);
    char s[160];
    std::snprintf(s, sizeof s, "val loss %.4f, MLM accuracy %.4f, action accuracy %.4f", m.loss, m.mlm_accuracy,
                  m.action_accuracy);
    v.shown = s;
    const double score = m.mlm_accuracy + m.action_accuracy;
    v.best = score > info.best;
    if (v.best) info.best = score;
    return v;
  }
  void save(int64_t, bool best) override {
    if (best) save_prevalent((fs::path(o.output_dir) / "best.safetensors").string(), model, info);
    save_prevalent((fs::path(o.output_dir) / "last.safetensors").string(), model, info, &opt);
  }

  PretrainMetrics last_window, last_validation;

 private:
  double lr_at(int64_t step) const {
    if (step < warmup_steps) return o.lr * double(step + 1) / double(warmup_steps);
    return o.lr * std::max(0.0, double(o.steps - step) / double(std::max<int64_t>(1, o.steps - warmup_steps)));
  }
  void finish_window() {
    if (!finished) finish(&window, mlm_sum, action_sum, o.loss);
    finished = true;
  }

  const PretrainOptions& o;
  const PretrainReader& reader;
  const PretrainReader* val;
  Prevalent& model;
  torch::optim::AdamW& opt;
  PrevalentCheckpoint& info;
  const torch::Device device;
  const int64_t warmup_steps, per_epoch;
  std::vector<int64_t> order;
  std::vector<torch::Tensor> params;
  PretrainBatch b;
  PretrainMetrics window;
  double mlm_sum = 0, action_sum = 0, lr = 0;
  bool finished = false;
};

}  // namespace

PretrainMetrics pretrain(const PretrainOptions& o) {
  set_torch_threads(o.threads);
  const torch::Device device = parse_device(o.device);
  require_positive("batch", o.batch);
  require_positive("accumulate", o.accumulate);
  require_positive("steps", o.steps);
  require_positive("eval_every", o.eval_every);
  require_positive("log_every", o.log_every);
  require_positive("lr", o.lr);
  if (!(o.warmup >= 0 && o.warmup <= 1)) throw OptionError("warmup", "must be in [0, 1]");
  ReaderOptions ro;
  ro.masking.seed = o.seed;
  ro.masking.probability = o.mask_probability;
  ro.layout = o.layout;
  ro.shuffle_epochs = o.shuffle_epochs;
  ro.threads = o.threads;
  if (o.features.empty()) throw OptionError("features", "pre-training needs the feature store");
  const PretrainReader reader(o.data, o.features, ro);
  if (reader.size() == 0) throw InputError(o.data, "", "holds no records");
  std::unique_ptr<PretrainReader> val;
  if (!o.val_data.empty()) val = std::make_unique<PretrainReader>(o.val_data, o.features, ro);
  const std::string data_sha = sha256_file(manifest_path(o.data));

  PrevalentCheckpoint info;
  info.config = o.model;
  info.config.vocab =
      int(RecordReader(manifest_path(o.data), "extra", reader.manifest().extra).integer_in("vocab_size", 1, kMaxModelSize));
  {
    PretrainBatch probe;
    const int64_t first = 0;
    reader.assemble(&first, 1, 0, &probe);
    info.config.visual_dim = int(probe.feature_dim);
  }
  if (info.config.max_positions < reader.max_length())
    throw OptionError("max_positions", "the shards hold " + std::to_string(reader.max_length()) + " tokens");
  info.extra = {{"data", o.data}, {"data_manifest_sha256", data_sha}, {"features", o.features},
                {"val_data", o.val_data}, {"batch", o.batch}, {"accumulate", o.accumulate}, {"steps", o.steps},
                {"lr", o.lr}, {"warmup", o.warmup}, {"weight_decay", o.weight_decay}, {"clip", o.clip},
                {"loss", o.loss == PretrainLoss::kBoth ? "both" : o.loss == PretrainLoss::kMlm ? "mlm" : "action"},
                {"mask_probability", o.mask_probability}, {"seed", o.seed}};

  torch::manual_seed(o.seed);
  Prevalent model(info.config);
  if (!o.resume.empty()) {
    PrevalentCheckpoint resumed;
    model = load_prevalent(o.resume, &resumed, torch::kCPU);
    if (resumed.extra.value("data_manifest_sha256", "") != data_sha)
      throw InputError(o.resume, "", "was trained on other data than " + o.data);
    info.config = resumed.config;
    info.step = resumed.step;
    info.epoch = resumed.epoch;
    info.position = resumed.position;
    info.best = resumed.best;
  }
  model->to(device);
  model->train();
  auto [decay, no_decay] = model->decay_groups();
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(decay, std::make_unique<torch::optim::AdamWOptions>(
                                 torch::optim::AdamWOptions(o.lr).weight_decay(o.weight_decay).eps(1e-6)));
  groups.emplace_back(no_decay,
                      std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions(o.lr).weight_decay(0).eps(1e-6)));
  torch::optim::AdamW opt(groups, torch::optim::AdamWOptions(o.lr));
  if (!o.resume.empty()) restore_optimizer_state(ShardReader(o.resume), *model, opt);

  fs::create_directories(o.output_dir);
  PretrainTrainer trainer(o, reader, val.get(), model, opt, info, device);
  const Validation last = run_training(
      "pretrain", "step", (fs::path(o.output_dir) / "train_log.tsv").string(),
      "step\tlr\tloss\tmlm_loss\tmlm_acc\taction_loss\taction_acc\tval_loss\tval_mlm_acc\tval_action_acc\tseconds\n",
      {.start = info.step, .iterations = o.steps, .stop = o.stop_after, .val_every = o.eval_every,
       .log_every = o.log_every, .row_per_log = true},
      trainer);
  return last.columns.empty() ? trainer.last_window : trainer.last_validation;
}

// ---- encode ----------------------------------------------------------------------------------

int64_t encode_instructions(const std::string& checkpoint, const std::vector<std::string>& files,
                            const std::string& bert_vocab, const std::string& out_file, const EncodeOptions& o) {
  set_torch_threads(o.threads);
  const torch::Device device = parse_device(o.device);
  PrevalentCheckpoint info;
  Prevalent model = load_prevalent(checkpoint, &info, device);
  model->eval();
  if (o.max_length > info.config.max_positions)
    throw OptionError("max_length", "the model has " + std::to_string(info.config.max_positions) + " positions");
  const WordPiece vocab = WordPiece::read(bert_vocab);
  if (int(vocab.size()) != info.config.vocab)
    throw InputError(bert_vocab, "", "has " + std::to_string(vocab.size()) + " tokens, the model " +
                                         std::to_string(info.config.vocab));
  std::vector<std::string> ids;
  std::vector<int64_t> tokens;
  std::vector<int32_t> lengths;
  const int L = o.max_length;
  for (const std::string& f : files)
    for (const R2RPath& p : read_r2r(f))
      for (size_t j = 0; j < p.instructions.size(); ++j) {
        ids.push_back(instruction_id(p.path_id, j));
        std::vector<int32_t> e = encode_instruction(vocab, p.instructions[j], o.split_sentences, L);
        lengths.push_back(int32_t(std::find(e.begin(), e.end(), vocab.pad_id()) - e.begin()));
        tokens.insert(tokens.end(), e.begin(), e.end());
      }
  const int64_t n = int64_t(ids.size()), H = info.config.hidden;
  std::vector<float> features(size_t(n) * size_t(L) * size_t(H));
  // Workers encode whole batches, each with a single-threaded BLAS, as synth-instructions decodes:
  // the features then do not depend on --threads (a multi-threaded GEMM rounds differently with
  // its thread count).
  const int64_t batches = (n + o.batch - 1) / o.batch;
  {
    ScopedBlasThreads single(1);
    parallel_for(size_t(batches), device.is_cpu() ? std::max(1, o.threads) : 1, [&](size_t bi) {
      torch::NoGradGuard no_grad;
      const int64_t b = int64_t(bi) * o.batch, m = std::min<int64_t>(o.batch, n - b);
      std::vector<int64_t> tok(tokens.begin() + b * L, tokens.begin() + (b + m) * L), mask(size_t(m * L));
      for (int64_t i = 0; i < m; ++i)
        for (int j = 0; j < L; ++j) mask[size_t(i * L + j)] = j < lengths[size_t(b + i)];
      const torch::Tensor out =
          model->language_features(to_tensor(tok, {m, L}, device), to_tensor(mask, {m, L}, device))
              .to(torch::kCPU).to(torch::kFloat).contiguous();
      std::memcpy(&features[size_t(b * L * H)], out.data_ptr<float>(), size_t(m * L * H) * 4);
    });
  }
  ShardWriter w;
  if (o.f16) {
    std::vector<uint16_t> half(features.size());
    float_to_half(features.data(), half.data(), features.size());
    w.add("features", DType::F16, {n, L, H}, half.data(), half.size() * 2);
  } else {
    w.add("features", DType::F32, {n, L, H}, features.data(), features.size() * 4);
  }
  std::vector<int32_t> tok32(tokens.begin(), tokens.end());
  w.add("input_ids", {n, int64_t(L)}, tok32);
  w.add("num_tokens", {n}, lengths);
  size_t width = 1;
  for (auto& s : ids) width = std::max(width, s.size());
  std::vector<uint8_t> table(ids.size() * width, 0);
  for (size_t i = 0; i < ids.size(); ++i) std::memcpy(&table[i * width], ids[i].data(), ids[i].size());
  w.add("instr_ids", DType::U8, {n, int64_t(width)}, table.data(), table.size());
  w.set_metadata("schema", "navforge.instruction_features");
  w.set_metadata("schema_version", "1");
  w.set_metadata("checkpoint_sha256", sha256_file(checkpoint));
  w.set_metadata("config", info.config.to_json().dump());
  w.set_metadata("layers", "language stream: embeddings + " + std::to_string(info.config.language_layers) +
                               " language layers");
  w.write(out_file);
  return n;
}

}  // namespace navforge
