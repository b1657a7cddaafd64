#pragma once
// The pre-training and fine-tuning files other tools read (docs/formats.md, "Exports"; the files other tools
// read"), made from a triplet set, so every file describes the same trajectories and teacher
// actions as the pre-training shards:
//
//   prevalent  PREVALENT's pre-training JSON: one record per instruction with instr_encoding
//              ([CLS] s1 [SEP] s2 [SEP] ..., padded to 80), path [(scan, vp, view, heading,
//              elevation)], teacher_actions (candidate index, STOP 0), teacher_action_emd
//              [(view, rel_heading, rel_elevation)], STOP (-1, 90, 90)
//   enc        HAMT/ScaleVLN *_enc.json: R2R records with instr_encodings (one per instruction)
//   duet       DUET pre-training jsonl: one line per instruction
//   hamt       HAMT pre-training jsonl: one line per path
//
// Each format is a writer in pipeline/src/export_<name>.cpp, listed once in export_formats().
#include <string>
#include <vector>

#include "navforge/formats/tokenizer.h"
#include "navforge/pipeline/triplets.h"

namespace navforge {

struct ExportRecord;  // one record's instructions and steps (pipeline/src/export_record.h)

// An export format: how its records are grouped and laid out, and the writer of one record.
struct ExportFormat {
  const char* name;
  bool per_path;             // one record per path, holding all its instructions (else one per instruction)
  bool json_list;            // one JSON list (else JSON lines)
  bool prevalent_encoding;   // by default PREVALENT's encoding: sentences split, padded to 80
  void (*write)(const ExportRecord& record, std::string& out);
};
const std::vector<ExportFormat>& export_formats();
// The format of that name; InputError naming the known ones otherwise.
const ExportFormat& export_format_from_name(const std::string& name);

struct ExportOptions {
  // Encodings: PREVALENT splits sentences and pads to 80; HAMT/DUET files hold [CLS] text [SEP]
  // unpadded (their loaders cut to their own maximum). -1 keeps the format's default.
  int split_sentences = -1;
  int max_length = -1;  // 0: no limit, no padding
  int threads = 1;
};

struct ExportStats {
  int64_t records = 0, instructions = 0, truncated = 0;
};

// Writes the file atomically.
ExportStats export_corpus(const TripletSet& triplets, const WordPiece& vocab, const ExportFormat& format,
                          const ExportOptions& options, const std::string& out_file);

}  // namespace navforge
