#pragma once
// R2R JSON (REFERENCE.md): a JSON array of {distance, scan, path_id, path, heading, instructions}.
// Fields other tools add (instr_encodings, ...) are kept in `extra` and written back.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace navforge {

struct R2RPath {
  double distance = 0;  // geodesic length in metres (2 decimals in the release)
  std::string scan;
  int64_t path_id = 0;
  std::vector<std::string> path;  // viewpoint ids, start first
  double heading = 0;             // start heading in radians, from +y, right positive
  std::vector<std::string> instructions;
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
};

// Validates every record: types, a non-empty path, unique path_ids. InputError names the file
// and the record ("record 12 (path_id 6250)").
std::vector<R2RPath> read_r2r(const std::string& file);
std::vector<R2RPath> parse_r2r(const std::string& text, const std::string& file_for_errors);
// One record per line inside a JSON array; the same records give the same bytes.
std::string r2r_to_json(const std::vector<R2RPath>& paths);
void write_r2r(const std::string& file, const std::vector<R2RPath>& paths);

}  // namespace navforge
