// DUET's pre-training jsonl: one line per instruction (instr_id, scan, path, heading, instr_encoding).
#include "export_record.h"
#include "navforge/formats/json_io.h"

namespace navforge {

void write_duet_record(const ExportRecord& r, std::string& out) {
  out += "{\"instr_id\":";
  append_json_string(out, r.table.instr_id(r.first));
  out += ",\"scan\":";
  append_json_string(out, r.scan());
  out += ",\"path\":";
  append_step_list(out, r, [&](std::string& o, size_t t) { append_json_string(o, r.viewpoint(t)); });
  out += ",\"heading\":";
  append_json_double(out, r.table.heading(r.first));
  out += ",\"instr_encoding\":";
  append_int_list(out, r.encodings[0]);
  out += '}';
}

}  // namespace navforge
