#include "navforge/pipeline/exporters.h"

#include <algorithm>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/r2r.h"
#include "navforge/pipeline/pretrain.h"

#include "export_record.h"

namespace navforge {

const std::vector<ExportFormat>& export_formats() {
  static const std::vector<ExportFormat> formats = {
      {"prevalent", false, true, true, write_prevalent_record},
      {"enc", true, true, false, write_enc_record},
      {"duet", false, false, false, write_duet_record},
      {"hamt", true, false, false, write_hamt_record},
  };
  return formats;
}

const ExportFormat& export_format_from_name(const std::string& name) {
  std::string known;
  for (const ExportFormat& f : export_formats()) {
    if (f.name == name) return f;
    known += std::string(known.empty() ? "" : ", ") + f.name;
  }
  throw OptionError("format", "'" + name + "' is not one of " + known);
}

void append_int_list(std::string& out, const std::vector<int32_t>& v) {
  out += '[';
  for (size_t k = 0; k < v.size(); ++k) {
    if (k) out += ',';
    append_json_int(out, v[k]);
  }
  out += ']';
}

namespace {

// A group of consecutive instructions of one path (make-triplets keeps them together).
struct PathGroup {
  size_t first, count;
};

std::vector<PathGroup> group_by_path(const InstructionTable& t) {
  std::vector<PathGroup> groups;
  for (size_t i = 0; i < t.size(); ++i)
    if (groups.empty() || t.path_id(i) != t.path_id(groups.back().first)) groups.push_back({i, 1});
    else ++groups.back().count;
  return groups;
}

}  // namespace

ExportStats export_corpus(const TripletSet& set, const WordPiece& vocab, const ExportFormat& format,
                          const ExportOptions& o, const std::string& out_file) {
  const InstructionTable& table = set.instructions();
  const bool split = o.split_sentences < 0 ? format.prevalent_encoding : o.split_sentences != 0;
  const int max_length = o.max_length < 0 ? (format.prevalent_encoding ? 80 : 0) : o.max_length;
  const bool json_list = format.json_list;

  ExportStats stats;
  std::vector<PathGroup> groups;
  if (format.per_path) groups = group_by_path(table);
  else
    for (size_t i = 0; i < table.size(); ++i) groups.push_back({i, 1});

  // Each record's text is built in parallel, then concatenated in order.
  std::vector<std::string> records(groups.size());
  std::vector<int64_t> truncated(groups.size());
  parallel_for(groups.size(), o.threads, [&](size_t g) {
    const PathGroup& grp = groups[g];
    std::vector<std::vector<int32_t>> enc(grp.count);
    for (size_t k = 0; k < grp.count; ++k) {
      bool cut = false;
      enc[k] = encode_instruction(vocab, table.text(grp.first + k), split, max_length, &cut);
      truncated[g] += cut;
    }
    std::vector<Triplet> steps;
    for (int t = 0; t < table.num_steps(grp.first); ++t) steps.push_back(set.get(table.first_triplet(grp.first) + t));
    format.write(ExportRecord{table, grp.first, grp.count, enc, steps}, records[g]);
  });

  AtomicFile f(out_file);
  if (json_list) f.write("[");
  for (size_t g = 0; g < records.size(); ++g) {
    if (json_list) f.write(r2r_separator(g));
    f.write(records[g]);
    if (!json_list) f.write("\n");
  }
  if (json_list) f.write(kR2RFileEnd);
  f.commit();
  stats.records = int64_t(records.size());
  stats.instructions = int64_t(table.size());
  for (int64_t t : truncated) stats.truncated += t;
  return stats;
}

}  // namespace navforge
