// synth-instructions --speaker: paths (R2R format) -> the same records with instructions written by a speaker.
#include <thread>

#include "navforge/common/options.h"
#include "navforge/common/provenance_options.h"
#include "navforge/common/tool.h"
#include "navforge/dist/dist.h"
#include "navforge/formats/error.h"
#include "navforge/formats/manifest.h"
#include "navforge/formats/partial_dataset.h"
#include "navforge/speaker/training.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Write instructions for R2R-format paths with a trained speaker (argmax, sampling or beam search).\n"
               "Each record gets `instructions` and `instruction_logprobs` (the model's log-probability of each).",
               "synth-instructions"};
  std::string ckpt, conn, store, in, out, mode = "argmax", vocab_file, device = "cpu";
  SpeakerDecodeOptions d;
  int threads = int(std::max(1u, std::thread::hardware_concurrency())), shard = 0, num_shards = 1;
  app.add_option("--speaker", ckpt, "speaker checkpoint (train-speaker's best.safetensors)")->required();
  // The run's provenance (what a rank's part is kept by: the inputs are added as their sha256s).
  ProvenanceOptions recorded(app);
  recorded.record(add_connectivity_option(app, &conn), conn);
  app.add_option("--features", store, "the feature store the speaker was trained with (if any)");
  app.add_option("--paths", in, "R2R-format paths (sample-paths output)")->required();
  app.add_option("-o,--output", out, "output R2R JSON")->required();
  app.add_option("--vocab", vocab_file, "check that the checkpoint's vocabulary is this file's");
  recorded.add_option("--mode", mode, "argmax, sample or beam")->capture_default_str();
  recorded.add_option("-k,--per-path", d.per_path, "instructions per path (sample: draws; beam: best of the beam)")->capture_default_str();
  recorded.add_option("--beam", d.beam, "beam width")->capture_default_str();
  recorded.add_option("--length-penalty", d.length_penalty, "beam ranks by logprob / length^alpha")->capture_default_str();
  recorded.add_option("--temperature", d.temperature, "sampling temperature")->capture_default_str();
  recorded.add_option("--top-k", d.top_k, "sample from the k likeliest words (0: all)")->capture_default_str();
  recorded.add_option("--top-p", d.top_p, "sample from the smallest set of words with this much probability")->capture_default_str();
  recorded.add_option("--max-length", d.max_length, "most words of an instruction")->capture_default_str();
  app.add_option("--seed", d.seed, "sampling seed")->capture_default_str();  // the provenance's own field
  recorded.add_option("--batch", d.batch, "paths per forward pass")->capture_default_str();
  add_threads_option(app, &threads);
  add_shard_options(app, &shard, &num_shards, "the I-th of N contiguous runs of whole batches");
  add_device_option(app, &device);
  return stage_main(app, argc, argv, [&](const Ranks& ranks) {
    apply_ranks(ranks, &shard, &num_shards);
    if (!speaker_decode_mode_from_name(mode, &d.mode)) throw InputError("", "--mode", "'" + mode + "' is not argmax, sample or beam");
    if (num_shards < 1 || shard < 0 || shard >= num_shards) throw InputError("", "--shard", "need 0 <= shard < num-shards");
    // Under mpirun each rank writes its batches as a part, kept by a rerun of the same run.
    Provenance run_of = recorded.provenance();
    run_of.seed = d.seed;
    if (ranks.size > 1) {
      run_of.inputs = {describe_input(ckpt), describe_input(in)};
      if (!store.empty()) run_of.inputs.push_back(describe_input(manifest_path(store)));
      if (have_rank_part(out, ranks, run_digest(run_of))) {
        std::fprintf(stderr, "synth-instructions: rank %d: %s is there from an earlier try; kept\n", ranks.rank,
                     rank_part(out, ranks).c_str());
        return;
      }
    }
    set_torch_threads(threads);
    d.threads = threads;
    const torch::Device dev = parse_device(device);
    SpeakerCheckpoint info;
    Speaker model = load_speaker(ckpt, &info, dev);
    R2RVocab vocab(info.vocab);
    if (!vocab_file.empty() && R2RVocab::read(vocab_file).words() != info.vocab)
      throw InputError(ckpt, "vocab", "the checkpoint's vocabulary is not " + vocab_file + "'s");
    std::vector<R2RPath> records = read_r2r(in);
    if (records.empty()) throw InputError(in, "", "holds no paths");
    SpeakerWorld world(conn, scans_of(records), store, speaker_checkpoint_agent(info, ckpt));
    // Shards are made of whole batches, so every batch is the same whatever the sharding.
    const size_t batches = (records.size() + size_t(d.batch) - 1) / size_t(d.batch);
    const size_t b0 = batches * size_t(shard) / size_t(num_shards), b1 = batches * size_t(shard + 1) / size_t(num_shards);
    const size_t begin = std::min(records.size(), b0 * size_t(d.batch)), end = std::min(records.size(), b1 * size_t(d.batch));
    std::vector<R2RPath> mine(records.begin() + long(begin), records.begin() + long(end));
    std::vector<SpeakerPath> paths;
    std::vector<int64_t> ids;
    for (size_t i = 0; i < mine.size(); ++i) {
      paths.push_back(world.prepare(mine[i], in, "record " + std::to_string(begin + i) + " (path_id " + std::to_string(mine[i].path_id) + ")"));
      ids.push_back(mine[i].path_id);
    }
    // After the paths: a path without features is named first, whatever the checkpoint.
    if (world.feature_dim() != info.config.feature_dim)
      throw InputError(ckpt, "config", "the speaker takes features of size " + std::to_string(info.config.feature_dim) +
                                           " (store dim " + std::to_string(info.config.store_dim) + " + 128), but " +
                                           (store.empty() ? std::string("no store was given") : store + " gives " +
                                                            std::to_string(world.feature_dim())));
    const double t0 = now_seconds();
    auto gen = generate_instructions(model, world, paths, ids, vocab, d, dev);
    const double dt = now_seconds() - t0;
    size_t count = 0;
    for (size_t i = 0; i < mine.size(); ++i) {
      mine[i].instructions.clear();
      nlohmann::ordered_json lps = nlohmann::ordered_json::array();
      for (auto& g : gen[i]) {
        mine[i].instructions.push_back(vocab.decode(g.words));
        lps.push_back(std::round(g.logprob * 1e4) / 1e4);
        ++count;
      }
      mine[i].extra["instruction_logprobs"] = lps;
    }
    if (ranks.size > 1) write_rank_part(out, ranks, run_digest(run_of), mine);
    else write_r2r(out, mine);
    std::fprintf(stderr, "synth-instructions: %zu instructions for %zu paths (%s) in %.2f s, %.1f instructions/s -> %s\n",
                 count, mine.size(), mode.c_str(), dt, double(count) / std::max(dt, 1e-9),
                 (ranks.size > 1 ? rank_part(out, ranks) : out).c_str());
  }, [&](const Ranks& ranks) {
    if (ranks.size == 1) return;
    join_rank_parts(out, ranks);
    std::fprintf(stderr, "synth-instructions: rank 0 joined the %d ranks' parts -> %s\n", ranks.size, out.c_str());
  });
}
