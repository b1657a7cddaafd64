#pragma once
// R2R JSON (docs/formats.md): a JSON array of {distance, scan, path_id, path, heading, instructions}.
// Fields other tools add (instr_encodings, ...) are kept in `extra` and written back.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "navforge/formats/conventions.h"
#include "navforge/formats/json_io.h"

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

// The instruction id of instruction j of a path, "<path_id>_<j>": instruction_id in
// formats/conventions.h.

// Validates every record: types, a non-empty path, unique path_ids. InputError names the file
// and the record ("record 12 (path_id 6250)").
std::vector<R2RPath> read_r2r(const std::string& file);
std::vector<R2RPath> parse_r2r(const std::string& text, const std::string& file_for_errors);
// One record of an R2R file as r2r_to_json writes it (no separators around it). path_at(k)
// gives the k-th viewpoint id as a string_view, so callers holding viewpoint indices need not
// build strings first, or as JsonText, already quoted (sample-paths quotes each id once).
template <class PathAt>
void append_r2r_record(std::string& out, double distance, std::string_view scan, int64_t path_id, size_t path_len,
                       PathAt&& path_at, double heading, const std::vector<std::string>& instructions,
                       const nlohmann::ordered_json* extra = nullptr) {
  out += "{\"distance\":";
  append_json_double(out, distance);
  out += ",\"scan\":";
  append_json_string(out, scan);
  out += ",\"path_id\":";
  append_json_int(out, path_id);
  out += ",\"path\":[";
  for (size_t k = 0; k < path_len; ++k) {
    if (k) out += ',';
    append_json_string(out, path_at(k));
  }
  out += "],\"heading\":";
  append_json_double(out, heading);
  out += ",\"instructions\":[";
  for (size_t k = 0; k < instructions.size(); ++k) {
    if (k) out += ',';
    append_json_string(out, instructions[k]);
  }
  out += ']';
  if (extra)
    for (auto it = extra->begin(); it != extra->end(); ++it) {
      out += ',';
      append_json_string(out, it.key());
      out += ':';
      out += it->dump();
    }
  out += '}';
}
// The separators of an R2R file, around records written by append_r2r_record: "[" + record
// + ",\n" + record ... + "\n]\n" (one record per line).
inline const char* r2r_separator(size_t record_index) { return record_index ? ",\n" : "\n"; }
constexpr const char* kR2RFileStart = "[";
constexpr const char* kR2RFileEnd = "\n]\n";

// One record per line inside a JSON array; the same records give the same bytes.
std::string r2r_to_json(const std::vector<R2RPath>& paths);
void write_r2r(const std::string& file, const std::vector<R2RPath>& paths);

// An R2R submission (the leaderboard's format): what run-follower writes and eval-nav scores,
// [{"instr_id": "<path_id>_<j>", "trajectory": [[viewpoint, heading, elevation], ...]}, ...].
struct TrajectoryPoint {
  std::string viewpoint;
  double heading = 0, elevation = 0;  // radians, MatterSim's
};
struct Trajectory {
  std::string instr_id;
  std::vector<TrajectoryPoint> points;
  std::string record;  // read: "record 3 (instr_id 6250_1)", for errors
};
// One trajectory per line inside the array.
std::string submission_json(const std::vector<Trajectory>& trajectories);
// InputError naming the file and the record for a malformed one, an empty trajectory or a
// repeated instr_id. A point may leave out its angles (read as 0).
std::vector<Trajectory> read_submission(const std::string& file);

}  // namespace navforge
