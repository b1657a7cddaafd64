// HAMT's pre-training jsonl: one line per path (its viewpoints, view indices, teacher views,
// absolute and relative angles, and every instruction's id and encoding).
#include "export_record.h"
#include "navforge/formats/json_io.h"

namespace navforge {

namespace {
void append_pair(std::string& out, double first, double second) {
  out += '[';
  append_json_double(out, first);
  out += ',';
  append_json_double(out, second);
  out += ']';
}
}  // namespace

void write_hamt_record(const ExportRecord& r, std::string& out) {
  out += "{\"scan\":";
  append_json_string(out, r.scan());
  out += ",\"path\":";
  append_step_list(out, r, [&](std::string& o, size_t t) { append_json_string(o, r.viewpoint(t)); });
  out += ",\"path_viewindex\":";
  append_step_list(out, r, [&](std::string& o, size_t t) { append_json_int(o, r.steps[t].view_index); });
  out += ",\"action_viewindex\":";
  append_step_list(out, r, [&](std::string& o, size_t t) { append_json_int(o, r.steps[t].teacher_view); });
  out += ",\"abs_pos_angles\":";
  append_step_list(out, r, [&](std::string& o, size_t t) { append_pair(o, r.steps[t].heading, r.steps[t].elevation); });
  out += ",\"rel_act_angles\":";
  append_step_list(out, r, [&](std::string& o, size_t t) {
    append_pair(o, r.steps[t].teacher_rel_heading, r.steps[t].teacher_rel_elevation);
  });
  out += ",\"instr_ids\":[";
  for (size_t k = 0; k < r.count; ++k) {
    if (k) out += ',';
    append_json_string(out, r.table.instr_id(r.first + k));
  }
  out += "],\"instr_encodings\":[";
  for (size_t k = 0; k < r.count; ++k) {
    if (k) out += ',';
    append_int_list(out, r.encodings[k]);
  }
  out += "]}";
}

}  // namespace navforge
