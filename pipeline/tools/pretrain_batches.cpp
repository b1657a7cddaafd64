// pretrain-batches: reads pre-training shards the way the pre-training stage does and either
// writes the batches (stacked, as safetensors: to inspect them or compare another reader) or
// measures the batch rate.
#include <cstdio>
#include <thread>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/formats/error.h"
#include "navforge/formats/shard.h"
#include "navforge/pipeline/pretrain.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Assemble PREVALENT batches from pre-training shards (write them, or time them).", "pretrain-batches"};
  std::string data, features, out, layout = "blocked";
  ReaderOptions o;
  o.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  int batch = 96, epoch = 0;
  int64_t first = 0, count = 1;
  app.add_option("--data", data, "pre-training shards folder (pretrain-shards)")->required();
  app.add_option("--features", features, "the feature store the triplets were made with (visual input)");
  app.add_option("--batch", batch, "batch size")->capture_default_str();
  app.add_option("--epoch", epoch, "epoch (seeds the masking and, with --shuffle-epochs, the order)")->capture_default_str();
  app.add_option("--first-batch", first, "first batch of the epoch")->capture_default_str();
  app.add_option("--batches", count, "batches to assemble (0: the rest of the epoch)")->capture_default_str();
  app.add_option("--seed", o.masking.seed, "masking seed")->capture_default_str();
  app.add_option("--mask-probability", o.masking.probability, "of each non-special token")->capture_default_str();
  app.add_option("--layout", layout, "orientation feature layout: blocked or interleaved")->capture_default_str();
  app.add_flag("--shuffle-epochs", o.shuffle_epochs, "visit shards and rows in a seeded order in epochs after 0");
  add_threads_option(app, &o.threads);
  app.add_option("-o,--output", out, "write the batches here, stacked along the first dimension");
  return tool_main(app, argc, argv, [&] {
    if (layout == "blocked") o.layout = AngleLayout::kBlocked;
    else if (layout == "interleaved") o.layout = AngleLayout::kInterleaved;
    else throw InputError("", "--layout", "'" + layout + "' is not blocked or interleaved");
    if (batch < 1) throw InputError("", "--batch", "must be at least 1");
    const PretrainReader reader(data, features, o);
    const std::vector<int64_t> order = reader.epoch_order(epoch);
    const int64_t per_epoch = (reader.size() + batch - 1) / batch;
    if (first < 0 || first >= per_epoch)
      throw InputError("", "--first-batch", "the epoch has " + std::to_string(per_epoch) + " batches");
    const int64_t last = count <= 0 ? per_epoch : std::min(per_epoch, first + count);
    PretrainBatch b;
    std::vector<int64_t> ids, labels, mask, action, view, sample;
    std::vector<float> visual;
    int64_t samples = 0;
    const double t0 = now_seconds();
    for (int64_t k = first; k < last; ++k) {
      reader.batch(order, epoch, k, batch, &b);
      samples += b.size;
      if (out.empty()) continue;
      ids.insert(ids.end(), b.input_ids.begin(), b.input_ids.end());
      labels.insert(labels.end(), b.mlm_labels.begin(), b.mlm_labels.end());
      mask.insert(mask.end(), b.attention_mask.begin(), b.attention_mask.end());
      action.insert(action.end(), b.teacher_action.begin(), b.teacher_action.end());
      view.insert(view.end(), b.teacher_view.begin(), b.teacher_view.end());
      sample.insert(sample.end(), b.sample.begin(), b.sample.end());
      visual.insert(visual.end(), b.visual.begin(), b.visual.end());
    }
    const double dt = now_seconds() - t0;
    std::fprintf(stderr, "pretrain-batches: %lld batches, %lld samples in %.3f s: %.1f batches/s, %.0f samples/s\n",
                 (long long)(last - first), (long long)samples, dt, dt > 0 ? double(last - first) / dt : 0.0,
                 dt > 0 ? double(samples) / dt : 0.0);
    if (out.empty()) return;
    const int64_t n = samples, L = reader.max_length();
    ShardWriter w;
    w.add("input_ids", {n, L}, ids);
    w.add("mlm_labels", {n, L}, labels);
    w.add("attention_mask", {n, L}, mask);
    w.add("teacher_action", {n}, action);
    w.add("teacher_view", {n}, view);
    w.add("sample", {n}, sample);
    if (!features.empty()) w.add("visual", {n, 36, int64_t(b.feature_dim)}, visual);
    w.set_metadata("schema", "navforge.pretrain_batches");
    w.set_metadata("batch", std::to_string(batch));
    w.set_metadata("epoch", std::to_string(epoch));
    w.write(out);
  });
}
