// HAMT's and ScaleVLN's *_enc.json: the path's R2R record with instr_encodings, one per instruction.
#include <nlohmann/json.hpp>

#include "export_record.h"
#include "navforge/formats/r2r.h"

namespace navforge {

void write_enc_record(const ExportRecord& r, std::string& out) {
  std::vector<std::string> texts;
  nlohmann::ordered_json extra;
  extra["instr_encodings"] = nlohmann::ordered_json::array();
  for (size_t k = 0; k < r.count; ++k) {
    texts.emplace_back(r.table.text(r.first + k));
    extra["instr_encodings"].push_back(r.encodings[k]);
  }
  append_r2r_record(out, r.table.distance(r.first), r.scan(), r.table.path_id(r.first), r.steps.size(),
                    [&](size_t t) { return r.viewpoint(t); }, r.table.heading(r.first), texts, &extra);
}

}  // namespace navforge
