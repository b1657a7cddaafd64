// PREVALENT's pre-training JSON: one record per instruction (its instr_encoding, the path's
// (scan, viewpoint, view, heading, elevation) steps, the teacher's candidate indices and their
// (view, relative heading, relative elevation), STOP as (-1, 90, 90)).
#include "export_record.h"
#include "navforge/formats/json_io.h"

namespace navforge {

void write_prevalent_record(const ExportRecord& r, std::string& out) {
  out += "{\"instr_id\":";
  append_json_string(out, r.table.instr_id(r.first));
  out += ",\"scan\":";
  append_json_string(out, r.scan());
  out += ",\"instr_encoding\":";
  append_int_list(out, r.encodings[0]);
  out += ",\"path\":";
  append_step_list(out, r, [&](std::string& o, size_t t) {
    o += '[';
    append_json_string(o, r.scan());
    o += ',';
    append_json_string(o, r.viewpoint(t));
    o += ',';
    append_json_int(o, r.steps[t].view_index);
    o += ',';
    append_json_double(o, r.steps[t].heading);
    o += ',';
    append_json_double(o, r.steps[t].elevation);
    o += ']';
  });
  out += ",\"teacher_actions\":";
  append_step_list(out, r, [&](std::string& o, size_t t) { append_json_int(o, r.steps[t].teacher_action); });
  out += ",\"teacher_action_emd\":";
  append_step_list(out, r, [&](std::string& o, size_t t) {
    const Triplet& s = r.steps[t];
    if (s.teacher_action == 0) {
      o += "[-1,90,90]";  // STOP, as PREVALENT writes it
      return;
    }
    o += '[';
    append_json_int(o, s.teacher_view);
    o += ',';
    append_json_double(o, s.teacher_rel_heading);
    o += ',';
    append_json_double(o, s.teacher_rel_elevation);
    o += ']';
  });
  out += '}';
}

}  // namespace navforge
