#include "navforge/pipeline/pretrain.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <numeric>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/dataset.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/sharded_output.h"
#include "navforge/formats/random.h"
#include "navforge/formats/version.h"
#include "navforge/sampler/geometry.h"

#include "navforge/corpus/columns.h"

namespace fs = std::filesystem;

namespace navforge {

// ---- pretrain-shards -------------------------------------------------------------------------

namespace {

std::string pretrain_shard_name(size_t index) { return numbered_shard_name("pretrain", index); }

// The salt of the global shuffle, which keeps it apart from the reader's draws of the same seed.
constexpr uint64_t kShuffleSalt = 0x73687566ull;  // apart from the reader's epoch-order and masking salts

// Tokens of one chunk's rows: U16 when the vocabulary fits, else I32.
struct TokenColumns {
  TokenColumns(int64_t n, int L, bool wide) : wide(wide), L(L), num_tokens(size_t(n)) {
    if (wide) ids32.resize(size_t(n) * size_t(L));
    else ids16.resize(size_t(n) * size_t(L));
  }
  bool wide;
  int L;
  std::vector<uint16_t> ids16;
  std::vector<int32_t> ids32;
  std::vector<int16_t> num_tokens;
};

}  // namespace

namespace {

// Every instruction of the table tokenized once, in parallel: L ids each (padded), its token
// count and how many were cut to L.
struct TokenizedTable {
  std::vector<int32_t> ids;
  std::vector<int16_t> lengths;
  int64_t truncated = 0;
};

TokenizedTable tokenize_table(const InstructionTable& table, const WordPiece& vocab, const PretrainShardOptions& o) {
  const int L = o.max_length;
  TokenizedTable t;
  t.ids.resize(table.size() * size_t(L));
  t.lengths.resize(table.size());
  std::vector<char> cut(table.size());
  parallel_for(table.size(), o.threads, [&](size_t i) {
    bool truncated = false;
    std::vector<int32_t> ids = encode_instruction(vocab, table.text(i), o.split_sentences, L, &truncated);
    std::copy(ids.begin(), ids.end(), t.ids.begin() + ptrdiff_t(i * size_t(L)));
    t.lengths[i] = int16_t(std::find(ids.begin(), ids.end(), vocab.pad_id()) - ids.begin());
    cut[i] = truncated;
  });
  t.truncated = std::count(cut.begin(), cut.end(), 1);
  return t;
}

// The global order: output row destination[i] holds triplet i (Fisher-Yates over the rows, seeded).
std::vector<int64_t> shuffled_destinations(int64_t n, uint64_t seed) {
  std::vector<int64_t> source(static_cast<size_t>(n)), destination(static_cast<size_t>(n));
  std::iota(source.begin(), source.end(), 0);
  Rng rng(hash_combine(seed, kShuffleSalt));
  shuffle(source, rng);
  for (int64_t p = 0; p < n; ++p) destination[size_t(source[size_t(p)])] = p;
  return destination;
}

// This process's shards, in chunks of as many as fit o.memory_bytes: per chunk, one pass over the
// triplets puts each in its row if that row is in the chunk, then the chunk's shards are written
// in parallel. Returns the passes made.
int64_t write_pretrain_shards(ShardedOutput& out, const TripletSet& triplets, const TokenizedTable& tokens,
                              const std::vector<int64_t>& destination, bool wide, const PretrainShardOptions& o) {
  const int K = triplets.max_candidates(), L = o.max_length;
  const int64_t N = triplets.size();
  const int64_t record_bytes = TripletColumns::row_bytes(K) + 2 /* num_tokens */ + int64_t(L) * (wide ? 4 : 2);
  const int64_t shards_per_chunk =
      std::max<int64_t>(1, o.memory_bytes / std::max<int64_t>(1, record_bytes * o.per_shard));
  const std::vector<size_t>& todo = out.todo();
  int64_t passes = 0;
  std::vector<int> slot_of(out.count(), -1);  // shard -> its buffer in this chunk
  for (size_t first = 0; first < todo.size(); first += size_t(shards_per_chunk)) {
    const size_t last = std::min(todo.size(), first + size_t(shards_per_chunk));
    // One buffer per output shard of the chunk.
    std::vector<TripletColumns> cols;
    std::vector<TokenColumns> tok;
    for (size_t k = first; k < last; ++k) {
      const int64_t n = std::min(o.per_shard, N - int64_t(todo[k]) * o.per_shard);
      slot_of[todo[k]] = int(k - first);
      cols.emplace_back(n, K);
      tok.emplace_back(n, L, wide);
    }
    ++passes;
    parallel_for(triplets.shard_count(), o.threads, [&](size_t s) {
      const int64_t rows = triplets.shard_records(s), start = triplets.shard_start(s);
      for (int64_t r = 0; r < rows; ++r) {
        const int64_t p = destination[size_t(start + r)];
        const int slot = slot_of[size_t(p / o.per_shard)];
        if (slot < 0) continue;
        const size_t k = size_t(slot);
        const int64_t row = p % o.per_shard;
        triplets.copy_to(s, r, cols[k], row);
        const size_t ins = size_t(cols[k].instruction[size_t(row)]);
        const int32_t* ids = &tokens.ids[ins * size_t(L)];
        TokenColumns& t = tok[k];
        if (wide) std::copy(ids, ids + L, &t.ids32[size_t(row) * size_t(L)]);
        else
          for (int j = 0; j < L; ++j) t.ids16[size_t(row) * size_t(L) + size_t(j)] = uint16_t(ids[j]);
        t.num_tokens[size_t(row)] = tokens.lengths[ins];
      }
    });
    parallel_for(cols.size(), o.threads, [&](size_t k) {
      const int64_t n = cols[k].rows();
      const TokenColumns& t = tok[k];
      out.write_shard(todo[first + k], n, [&](const std::string& path) {
        ShardWriter w;
        cols[k].add_to(w);
        if (wide) w.add_borrowed("input_ids", DType::I32, {n, L}, t.ids32.data(), t.ids32.size() * 4);
        else w.add_borrowed("input_ids", DType::U16, {n, L}, t.ids16.data(), t.ids16.size() * 2);
        w.add_borrowed("num_tokens", DType::I16, {n}, t.num_tokens.data(), t.num_tokens.size() * 2);
        w.set_metadata("schema", kPretrainSchema);
        w.set_metadata("schema_version", std::to_string(kPretrainSchemaVersion));
        w.set_metadata("run", out.run());
        w.write(path);
      });
    });
    for (size_t k = first; k < last; ++k) slot_of[todo[k]] = -1;
  }
  return passes;
}

}  // namespace

PretrainShardStats make_pretrain_shards(const std::string& triplets_dir, const std::string& bert_vocab,
                                        const std::string& out_dir, const PretrainShardOptions& o,
                                        Provenance provenance) {
  if (o.max_length < 2) throw OptionError("max_length", "must be at least 2 ([CLS] and [SEP])");
  if (o.per_shard < 1) throw OptionError("per_shard", "must be at least 1");
  if (fs::exists(out_dir)) throw InputError(out_dir, "", "output folder exists already");
  const TripletSet triplets(triplets_dir);
  const InstructionTable& table = triplets.instructions();
  const WordPiece vocab = WordPiece::read(bert_vocab);
  const bool wide = vocab.size() > 65536;
  const int L = o.max_length;
  const int K = triplets.max_candidates();
  const int64_t N = triplets.size();
  PretrainShardStats stats;
  stats.records = N;
  stats.instructions = int64_t(table.size());

  double t0 = now_seconds();
  const TokenizedTable tokens = tokenize_table(table, vocab, o);
  stats.truncated = tokens.truncated;
  stats.tokenize_seconds = now_seconds() - t0;

  t0 = now_seconds();
  const std::vector<int64_t> destination = shuffled_destinations(N, o.seed);
  const int64_t num_shards = std::max<int64_t>(1, (N + o.per_shard - 1) / o.per_shard);

  // The output, possibly shared with other processes of the same run (PartialDataset).
  Manifest m;
  m.schema = kPretrainSchema;
  m.schema_version = kPretrainSchemaVersion;
  m.provenance = std::move(provenance);
  if (m.provenance.version.empty()) m.provenance.version = NAVFORGE_VERSION;
  m.provenance.seed = o.seed;
  m.provenance.inputs.push_back(describe_input(manifest_path(triplets_dir)));
  m.provenance.inputs.push_back(describe_input(bert_vocab));
  const std::string run = run_digest(m.provenance);
  auto records_in = [&](int64_t s) { return std::min(o.per_shard, N - s * o.per_shard); };
  ShardedOutput out(out_dir, run, o.shard, o.num_shards, size_t(num_shards), pretrain_shard_name);
  const std::vector<size_t>& todo = out.todo();
  stats.shards_reused = out.reused();
  stats.passes = write_pretrain_shards(out, triplets, tokens, destination, wide, o);
  stats.shards = num_shards;
  stats.shards_written = int64_t(todo.size());
  stats.shuffle_seconds = now_seconds() - t0;

  // Whoever finds every shard present (rank 0 under MPI) writes the table and the manifest.
  if (!o.finish) return stats;
  stats.complete = out.finish(o.threads, [&](size_t s, const std::string&) { return records_in(int64_t(s)); },
                              [&](const std::string& tmp, const std::vector<ShardEntry>& entries) {
    fs::copy_file(fs::path(triplets_dir) / "instructions.safetensors", fs::path(tmp) / "instructions.safetensors",
                  fs::copy_options::overwrite_existing);
    m.shards = entries;
    const ShardEntry table_entry = describe_shard(tmp, "instructions.safetensors", stats.instructions);
    m.extra["max_length"] = L;
    m.extra["max_candidates"] = K;
    m.extra["agent"] = triplets.manifest().extra.value("agent", "continuous");
    m.extra["split_sentences"] = o.split_sentences;
    m.extra["token_dtype"] = wide ? "I32" : "U16";
    m.extra["vocab_size"] = int64_t(vocab.size());
    m.extra["special_ids"] = {{"pad", vocab.pad_id()}, {"unk", vocab.unk_id()}, {"cls", vocab.cls_id()},
                              {"sep", vocab.sep_id()}, {"mask", vocab.mask_id()}};
    m.extra["instructions"] = stats.instructions;
    m.extra["truncated"] = stats.truncated;
    m.extra["instruction_table"] = {{"file", table_entry.file}, {"bytes", table_entry.bytes},
                                    {"sha256", table_entry.sha256}};
    m.extra["feature_keys"] = int64_t(table.keys().size());
    write_manifest(tmp, m);
  });
  return stats;
}

}  // namespace navforge
