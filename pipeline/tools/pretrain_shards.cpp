// pretrain-shards: a triplet set -> tokenized, globally shuffled, fixed-width pre-training shards
// (docs/formats.md, navforge.pretrain). Masking is left to the reader.
#include <cstdio>
#include <thread>

#include "navforge/common/options.h"
#include "navforge/common/provenance_options.h"
#include "navforge/common/tool.h"
#include "navforge/dist/dist.h"
#include "navforge/pipeline/pretrain.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Tokenize and shuffle a triplet set into pre-training shards.", "pretrain-shards"};
  std::string triplets, vocab, out;
  PretrainShardOptions o;
  o.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  bool no_split = false;
  double memory_mb = double(o.memory_bytes >> 20);
  ProvenanceOptions recorded(app);
  recorded.add_option("--triplets", triplets, "triplet set folder (make-triplets)")->required();
  recorded.add_option("--bert-vocab", vocab, "bert-base-uncased vocab.txt")->required();
  app.add_option("-o,--output", out, "output folder (must not exist)")->required();
  recorded.add_option("--max-length", o.max_length, "tokens per instruction, [CLS] and [SEP]s included")->capture_default_str();
  app.add_flag("--no-split-sentences", no_split, "[CLS] text [SEP] instead of one [SEP] per sentence");
  recorded.derived("split_sentences", [&] { return !no_split; });
  recorded.add_option("--per-shard", o.per_shard, "records per shard")->capture_default_str();
  app.add_option("--seed", o.seed, "seed of the global shuffle")->capture_default_str();
  app.add_option("--memory-mb", memory_mb, "records held in memory at once by the shuffle (MB); more passes below")
      ->capture_default_str();
  add_threads_option(app, &o.threads);
  add_shard_options(app, &o.shard, &o.num_shards, "the shards s with s % N == I");
  PretrainShardStats s;
  double t0 = 0;
  auto run = [&](const Ranks& ranks, bool finish) {
    o.split_sentences = !no_split;
    o.memory_bytes = int64_t(memory_mb * 1048576.0);
    apply_ranks(ranks, &o.shard, &o.num_shards);
    o.finish = finish;
    t0 = now_seconds();
    s = make_pretrain_shards(triplets, vocab, out, o, recorded.provenance());
  };
  auto report = [&] {
    const double dt = now_seconds() - t0;
    print_shard_progress("pretrain-shards", o.shard, o.num_shards, s.shards_written, s.shards_reused, s.complete);
    std::fprintf(stderr,
                 "pretrain-shards: %lld records of %lld instructions (%lld truncated to %d tokens) -> %lld shards "
                 "in %d pass(es); tokenize %.2f s, shuffle+write %.2f s, total %.2f s (%.0f records/s) -> %s\n",
                 (long long)s.records, (long long)s.instructions, (long long)s.truncated, o.max_length,
                 (long long)s.shards, s.passes, s.tokenize_seconds, s.shuffle_seconds, dt,
                 dt > 0 ? double(s.records) / dt : 0.0, out.c_str());
  };
  return sharded_stage_main(app, argc, argv, [&](const Ranks& r, bool finish) {
    run(r, finish);
    report();
  });
}
