#include "navforge/pipeline/exporters.h"

#include <algorithm>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/r2r.h"
#include "navforge/pipeline/pretrain.h"

namespace navforge {

ExportFormat export_format_from_name(const std::string& name) {
  if (name == "prevalent") return ExportFormat::kPrevalent;
  if (name == "enc") return ExportFormat::kEnc;
  if (name == "duet") return ExportFormat::kDuet;
  if (name == "hamt") return ExportFormat::kHamt;
  throw InputError("", "--format", "'" + name + "' is not one of prevalent, enc, duet, hamt");
}

namespace {

void append_int_list(std::string& out, const std::vector<int32_t>& v) {
  out += '[';
  for (size_t k = 0; k < v.size(); ++k) {
    if (k) out += ',';
    append_json_int(out, v[k]);
  }
  out += ']';
}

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

ExportStats export_corpus(const TripletSet& set, const WordPiece& vocab, ExportFormat format, const ExportOptions& o,
                          const std::string& out_file) {
  const InstructionTable& table = set.instructions();
  const bool prevalent = format == ExportFormat::kPrevalent;
  const bool split = o.split_sentences < 0 ? prevalent : o.split_sentences != 0;
  const int max_length = o.max_length < 0 ? (prevalent ? 80 : 0) : o.max_length;
  const bool per_path = format == ExportFormat::kEnc || format == ExportFormat::kHamt;
  const bool json_list = format == ExportFormat::kPrevalent || format == ExportFormat::kEnc;

  ExportStats stats;
  std::vector<PathGroup> groups;
  if (per_path) groups = group_by_path(table);
  else
    for (size_t i = 0; i < table.size(); ++i) groups.push_back({i, 1});

  // Each record's text is built in parallel, then concatenated in order.
  std::vector<std::string> records(groups.size());
  std::vector<int64_t> truncated(groups.size());
  parallel_for(groups.size(), o.threads, [&](size_t g) {
    const PathGroup& grp = groups[g];
    const size_t i0 = grp.first;
    std::string& out = records[g];
    std::vector<std::vector<int32_t>> enc(grp.count);
    for (size_t k = 0; k < grp.count; ++k) {
      bool cut = false;
      enc[k] = encode_instruction(vocab, table.text(i0 + k), split, max_length, &cut);
      truncated[g] += cut;
    }
    std::vector<Triplet> steps;
    for (int t = 0; t < table.num_steps(i0); ++t) steps.push_back(set.get(table.first_triplet(i0) + t));
    const std::string& scan = table.scan(i0);
    auto vp = [&](size_t t) { return table.viewpoint(steps[t].feature_index); };
    auto angle_pairs = [&](auto&& first, auto&& second) {
      out += '[';
      for (size_t t = 0; t < steps.size(); ++t) {
        if (t) out += ',';
        out += '[';
        append_json_double(out, first(steps[t]));
        out += ',';
        append_json_double(out, second(steps[t]));
        out += ']';
      }
      out += ']';
    };
    switch (format) {
      case ExportFormat::kPrevalent: {
        out += "{\"instr_id\":";
        append_json_string(out, table.instr_id(i0));
        out += ",\"scan\":";
        append_json_string(out, scan);
        out += ",\"instr_encoding\":";
        append_int_list(out, enc[0]);
        out += ",\"path\":[";
        for (size_t t = 0; t < steps.size(); ++t) {
          if (t) out += ',';
          out += '[';
          append_json_string(out, scan);
          out += ',';
          append_json_string(out, vp(t));
          out += ',';
          append_json_int(out, steps[t].view_index);
          out += ',';
          append_json_double(out, steps[t].heading);
          out += ',';
          append_json_double(out, steps[t].elevation);
          out += ']';
        }
        out += "],\"teacher_actions\":[";
        for (size_t t = 0; t < steps.size(); ++t) {
          if (t) out += ',';
          append_json_int(out, steps[t].teacher_action);
        }
        out += "],\"teacher_action_emd\":[";
        for (size_t t = 0; t < steps.size(); ++t) {
          if (t) out += ',';
          if (steps[t].teacher_action == 0) {
            out += "[-1,90,90]";  // STOP, as PREVALENT writes it
            continue;
          }
          out += '[';
          append_json_int(out, steps[t].teacher_view);
          out += ',';
          append_json_double(out, steps[t].teacher_rel_heading);
          out += ',';
          append_json_double(out, steps[t].teacher_rel_elevation);
          out += ']';
        }
        out += "]}";
        break;
      }
      case ExportFormat::kEnc: {
        std::vector<std::string> texts;
        nlohmann::ordered_json extra;
        extra["instr_encodings"] = nlohmann::ordered_json::array();
        for (size_t k = 0; k < grp.count; ++k) {
          texts.emplace_back(table.text(i0 + k));
          extra["instr_encodings"].push_back(enc[k]);
        }
        append_r2r_record(out, table.distance(i0), scan, table.path_id(i0), steps.size(), vp, table.heading(i0), texts,
                          &extra);
        break;
      }
      case ExportFormat::kDuet: {
        out += "{\"instr_id\":";
        append_json_string(out, table.instr_id(i0));
        out += ",\"scan\":";
        append_json_string(out, scan);
        out += ",\"path\":[";
        for (size_t t = 0; t < steps.size(); ++t) {
          if (t) out += ',';
          append_json_string(out, vp(t));
        }
        out += "],\"heading\":";
        append_json_double(out, table.heading(i0));
        out += ",\"instr_encoding\":";
        append_int_list(out, enc[0]);
        out += '}';
        break;
      }
      case ExportFormat::kHamt: {
        out += "{\"scan\":";
        append_json_string(out, scan);
        out += ",\"path\":[";
        for (size_t t = 0; t < steps.size(); ++t) {
          if (t) out += ',';
          append_json_string(out, vp(t));
        }
        out += "],\"path_viewindex\":[";
        for (size_t t = 0; t < steps.size(); ++t) {
          if (t) out += ',';
          append_json_int(out, steps[t].view_index);
        }
        out += "],\"action_viewindex\":[";
        for (size_t t = 0; t < steps.size(); ++t) {
          if (t) out += ',';
          append_json_int(out, steps[t].teacher_view);
        }
        out += "],\"abs_pos_angles\":";
        angle_pairs([](const Triplet& s) { return double(s.heading); }, [](const Triplet& s) { return double(s.elevation); });
        out += ",\"rel_act_angles\":";
        angle_pairs([](const Triplet& s) { return double(s.teacher_rel_heading); },
                    [](const Triplet& s) { return double(s.teacher_rel_elevation); });
        out += ",\"instr_ids\":[";
        for (size_t k = 0; k < grp.count; ++k) {
          if (k) out += ',';
          append_json_string(out, table.instr_id(i0 + k));
        }
        out += "],\"instr_encodings\":[";
        for (size_t k = 0; k < grp.count; ++k) {
          if (k) out += ',';
          append_int_list(out, enc[k]);
        }
        out += "]}";
        break;
      }
    }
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
