#pragma once
// pretrain-shards: a triplet set -> the pre-training shards (docs/formats.md, schema
// navforge.pretrain; navforge/corpus/pretrain_reader.h reads them).
#include <cstdint>
#include <string>

#include "navforge/corpus/pretrain_reader.h"
#include "navforge/formats/manifest.h"

namespace navforge {

struct PretrainShardOptions {
  int max_length = 80;
  bool split_sentences = true;
  int64_t per_shard = 65536;  // records per shard
  uint64_t seed = 0;
  // Record bytes held in memory at once by the shuffle: the output is made in chunks of whole
  // shards that fit, each chunk one sequential pass over the (mapped) triplet shards.
  int64_t memory_bytes = int64_t(4) << 30;
  int threads = 1;
  int shard = 0, num_shards = 1;  // this process makes the shards s with s % num_shards == shard
  bool finish = true;             // write the table and manifest when every shard is there (false: rank != 0)
};

struct PretrainShardStats {
  int64_t records = 0, instructions = 0, truncated = 0, shards = 0;
  int passes = 0;
  double tokenize_seconds = 0, shuffle_seconds = 0;
  int64_t shards_written = 0, shards_reused = 0;  // by this process; reused: there from an earlier try
  bool complete = false;                          // the folder is in place (else other shards are to come)
};

PretrainShardStats make_pretrain_shards(const std::string& triplets_dir, const std::string& bert_vocab,
                                        const std::string& out_dir, const PretrainShardOptions& options,
                                        Provenance provenance);

}  // namespace navforge
