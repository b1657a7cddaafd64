#pragma once
// One record of an export (docs/formats.md, "Exports"), as every format's writer sees it, and the
// writers, one file each (export_<name>.cpp), listed once in exporters.cpp's export_formats().
#include <string>
#include <vector>

#include "navforge/pipeline/triplets.h"

namespace navforge {

struct ExportRecord {
  const InstructionTable& table;
  size_t first, count;                                 // its instructions (a path's, for per-path formats)
  const std::vector<std::vector<int32_t>>& encodings;  // each one's token ids
  const std::vector<Triplet>& steps;                   // the path's steps

  const std::string& scan() const { return table.scan(first); }
  std::string viewpoint(size_t t) const { return table.viewpoint(steps[t].feature_index); }
};

// JSON text helpers the writers share: [1,2,3]; [x(s0),x(s1),...] over the steps.
void append_int_list(std::string& out, const std::vector<int32_t>& v);
template <class Value>
void append_step_list(std::string& out, const ExportRecord& r, Value&& value) {
  out += '[';
  for (size_t t = 0; t < r.steps.size(); ++t) {
    if (t) out += ',';
    value(out, t);
  }
  out += ']';
}

void write_prevalent_record(const ExportRecord& r, std::string& out);
void write_enc_record(const ExportRecord& r, std::string& out);
void write_duet_record(const ExportRecord& r, std::string& out);
void write_hamt_record(const ExportRecord& r, std::string& out);

}  // namespace navforge
