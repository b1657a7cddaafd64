// pretrain: the PREVALENT encoder (MLM + action prediction) trained on pre-training shards and a
// feature store (docs/pretrain.md). Runs on a CUDA device with --device cuda when libtorch has one.
#include <cstdio>
#include <thread>
#include <tuple>
#include <vector>

#include "navforge/common/resume_option.h"
#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/formats/error.h"
#include "navforge/pretrain/training.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Pre-train the PREVALENT encoder on navforge pre-training shards.", "pretrain"};
  PretrainOptions o;
  o.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  std::string config = "base", loss = "both", layout = "blocked", action_head = "cls";
  int hidden = 0, heads = 0, ffn = 0, language_layers = -1, cross_layers = -1;
  double dropout = -1;
  bool no_shuffle_epochs = false;
  app.add_option("--data", o.data, "pre-training shards (pretrain-shards)")->required();
  app.add_option("--features", o.features, "the feature store the triplets were made with")->required();
  app.add_option("--val-data", o.val_data, "held-out pre-training shards (same store) for the accuracies");
  app.add_option("-o,--output", o.output_dir, "output folder: last/best.safetensors, train_log.tsv")->required();
  add_resume_option(app, &o.resume);
  app.add_option("--config", config, "base (the release: BERT-base, 9 + 4 layers) or tiny")->capture_default_str();
  app.add_option("--hidden", hidden, "override the configuration's hidden size");
  app.add_option("--heads", heads, "attention heads");
  app.add_option("--ffn", ffn, "feed-forward size");
  app.add_option("--language-layers", language_layers, "language layers (release 9)");
  app.add_option("--cross-layers", cross_layers, "cross-modal layers (release 4, paper 3)");
  app.add_option("--dropout", dropout, "dropout (0.1)");
  app.add_option("--action-head", action_head,
                 "cls (the release: the pooled [CLS] alone) or candidates (scores each candidate's view)")
      ->check(CLI::IsMember({"cls", "candidates"}))
      ->capture_default_str();
  app.add_option("--loss", loss, "both, mlm or action (the paper's ablation)")->capture_default_str();
  app.add_option("--batch", o.batch, "samples per batch")->capture_default_str();
  app.add_option("--accumulate", o.accumulate, "batches per optimizer step")->capture_default_str();
  app.add_option("--steps,--iterations", o.steps, "optimizer steps (--iterations: the name train-speaker and train-follower use)")->capture_default_str();
  app.add_option("--stop-after", o.stop_after, "stop at this step with a resumable checkpoint (jobs in pieces)");
  app.add_option("--lr", o.lr, "peak learning rate (AdamW)")->capture_default_str();
  app.add_option("--warmup", o.warmup, "fraction of the steps with a linear warm-up, then linear decay to 0")
      ->capture_default_str();
  app.add_option("--weight-decay", o.weight_decay, "AdamW decay (not on biases and LayerNorms)")->capture_default_str();
  app.add_option("--clip", o.clip, "gradient norm clip (0: none)")->capture_default_str();
  app.add_option("--mask-probability", o.mask_probability, "MLM masking of non-special tokens")->capture_default_str();
  app.add_option("--layout", layout, "orientation features: blocked or interleaved")->capture_default_str();
  app.add_flag("--no-shuffle-epochs", no_shuffle_epochs, "visit the shards in stored order in every epoch");
  app.add_option("--eval-every,--val-every", o.eval_every, "steps between validations and checkpoints (--val-every: the trainers' name)")->capture_default_str();
  app.add_option("--eval-batches", o.eval_batches, "validation batches (0: all)")->capture_default_str();
  app.add_option("--log-every", o.log_every, "steps between log lines")->capture_default_str();
  app.add_option("--seed", o.seed, "seed (initialisation, dropout, masking, epoch orders)")->capture_default_str();
  add_threads_option(app, &o.threads);
  add_device_option(app, &o.device);
  return tool_main(app, argc, argv, [&] {
    if (config == "base") o.model = PrevalentConfig::base();
    else if (config == "tiny") o.model = PrevalentConfig::tiny();
    else throw InputError("", "--config", "'" + config + "' is not base or tiny");
    // The model's sizes: each flag given with --resume must equal the checkpoint's value, and so
    // must, with --config given, each size of the preset that no flag of its own overrides.
    const std::vector<std::tuple<std::string, std::string, double>> sizes = {
        {"--hidden", "hidden", o.model.hidden}, {"--heads", "heads", o.model.heads}, {"--ffn", "ffn", o.model.ffn},
        {"--language-layers", "language_layers", o.model.language_layers},
        {"--cross-layers", "cross_layers", o.model.cross_layers}, {"--dropout", "dropout", o.model.dropout},
        {"", "max_positions", o.model.max_positions}};
    std::vector<ResumeCheckedOption> checked = {{"--action-head", "action_head"}};
    for (const auto& [flag, key, preset_value] : sizes) {
      if (!flag.empty()) checked.push_back({flag, key});
      char text[32];
      std::snprintf(text, sizeof text, "%g", preset_value);
      if (app.count("--config") && (flag.empty() || !app.count(flag))) checked.push_back({"--config", key, text});
    }
    check_resume_options(app, &o.resume, checked);
    if (hidden > 0) o.model.hidden = hidden;
    if (heads > 0) o.model.heads = heads;
    if (ffn > 0) o.model.ffn = ffn;
    if (language_layers >= 0) o.model.language_layers = language_layers;
    if (cross_layers >= 0) o.model.cross_layers = cross_layers;
    if (dropout >= 0) o.model.dropout = dropout;
    o.model.action_head = action_head;
    if (o.model.hidden % o.model.heads) throw InputError("", "--heads", "must divide --hidden");
    if (!pretrain_loss_from_name(loss, &o.loss)) throw InputError("", "--loss", "'" + loss + "' is not both, mlm or action");
    if (layout == "blocked") o.layout = AngleLayout::kBlocked;
    else if (layout == "interleaved") o.layout = AngleLayout::kInterleaved;
    else throw InputError("", "--layout", "'" + layout + "' is not blocked or interleaved");
    o.shuffle_epochs = !no_shuffle_epochs;
    const PretrainMetrics m = pretrain(o);
    std::printf("final: loss %.4f, MLM accuracy %.4f, action accuracy %.4f (%lld samples)\n", m.loss, m.mlm_accuracy,
                m.action_accuracy, (long long)m.samples);
  });
}
