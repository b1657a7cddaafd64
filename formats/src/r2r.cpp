#include "navforge/formats/r2r.h"

#include <set>
#include <unordered_map>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"

namespace navforge {
namespace {
const char* kFields[] = {"distance", "scan", "path_id", "path", "heading", "instructions"};
}

std::vector<R2RPath> parse_r2r(const std::string& text, const std::string& file) {
  nlohmann::json j = parse_json_text(text, file);
  if (!j.is_array()) throw InputError(file, "", "an R2R file is a JSON array, found " + json_type_name(j));
  std::vector<R2RPath> out;
  out.reserve(j.size());
  std::unordered_map<int64_t, size_t> first_of;
  for (size_t i = 0; i < j.size(); ++i) {
    std::string rec = "record " + std::to_string(i);
    if (j[i].is_object() && j[i].contains("path_id") && j[i]["path_id"].is_number_integer())
      rec += " (path_id " + std::to_string(j[i]["path_id"].get<int64_t>()) + ")";
    RecordReader r(file, rec, j[i]);
    R2RPath p;
    p.distance = r.number("distance");
    if (p.distance < 0) r.fail("distance is negative");
    p.scan = r.string("scan");
    if (p.scan.empty()) r.fail("scan is empty");
    p.path_id = r.integer("path_id");
    p.heading = r.number("heading");
    const auto& path = r.array("path");
    if (path.empty()) r.fail("path is empty");
    for (size_t k = 0; k < path.size(); ++k) {
      if (!path[k].is_string() || path[k].get_ref<const std::string&>().empty())
        r.fail("path[" + std::to_string(k) + "] must be a viewpoint id string");
      p.path.push_back(path[k].get<std::string>());
    }
    const auto& ins = r.array("instructions");
    for (size_t k = 0; k < ins.size(); ++k) {
      if (!ins[k].is_string()) r.fail("instructions[" + std::to_string(k) + "] must be a string");
      p.instructions.push_back(ins[k].get<std::string>());
    }
    for (auto it = j[i].begin(); it != j[i].end(); ++it) {
      bool known = false;
      for (auto* f : kFields) known |= it.key() == f;
      if (!known) p.extra[it.key()] = *it;
    }
    auto [pos, fresh] = first_of.emplace(p.path_id, i);
    if (!fresh) r.fail("duplicate path_id, first used by record " + std::to_string(pos->second));
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<R2RPath> read_r2r(const std::string& file) { return parse_r2r(read_file(file), file); }

std::string r2r_to_json(const std::vector<R2RPath>& paths) {
  // Written by hand rather than through nlohmann::json: building a JSON tree per record costs
  // more than sampling the paths does.
  std::string out = kR2RFileStart;
  size_t estimate = 16;
  for (const auto& p : paths) estimate += 120 + p.scan.size() + p.path.size() * 36 + p.instructions.size() * 160;
  out.reserve(estimate);
  for (size_t i = 0; i < paths.size(); ++i) {
    const auto& p = paths[i];
    out += r2r_separator(i);
    append_r2r_record(out, p.distance, p.scan, p.path_id, p.path.size(),
                      [&](size_t k) -> std::string_view { return p.path[k]; }, p.heading, p.instructions,
                      p.extra.empty() ? nullptr : &p.extra);
  }
  out += kR2RFileEnd;
  return out;
}

void write_r2r(const std::string& file, const std::vector<R2RPath>& paths) {
  write_file_atomic(file, r2r_to_json(paths));
}

std::string submission_json(const std::vector<Trajectory>& trajectories) {
  std::string out = "[";
  for (size_t i = 0; i < trajectories.size(); ++i) {
    out += i ? ",\n{\"instr_id\":" : "\n{\"instr_id\":";
    append_json_string(out, trajectories[i].instr_id);
    out += ",\"trajectory\":[";
    for (size_t k = 0; k < trajectories[i].points.size(); ++k) {
      const TrajectoryPoint& p = trajectories[i].points[k];
      if (k) out += ',';
      out += '[';
      append_json_string(out, p.viewpoint);
      out += ',';
      append_json_double(out, p.heading);
      out += ',';
      append_json_double(out, p.elevation);
      out += ']';
    }
    out += "]}";
  }
  out += "\n]\n";
  return out;
}

std::vector<Trajectory> read_submission(const std::string& file) {
  const nlohmann::json j = parse_json_file(file);
  if (!j.is_array()) throw InputError(file, "", "a submission is a JSON array of {instr_id, trajectory}");
  std::vector<Trajectory> out;
  std::set<std::string> seen;
  for (size_t i = 0; i < j.size(); ++i) {
    RecordReader r(file, "record " + std::to_string(i), j[i]);
    if (!j[i].is_object()) r.fail("is not an object");
    Trajectory t;
    t.instr_id = r.string("instr_id");
    t.record = "record " + std::to_string(i) + " (instr_id " + t.instr_id + ")";
    RecordReader rr(file, t.record, j[i]);
    const nlohmann::json& traj = rr.array("trajectory");
    if (traj.empty()) rr.fail("trajectory is empty");
    for (size_t k = 0; k < traj.size(); ++k) {
      const nlohmann::json& point = traj[k];
      if (!point.is_array() || point.empty() || !point[0].is_string())
        rr.fail("trajectory point " + std::to_string(k) + " is not [viewpoint, heading, elevation]");
      for (size_t c = 1; c < point.size(); ++c)
        if (!point[c].is_number()) rr.fail("trajectory point " + std::to_string(k) + " has a non-numeric angle");
      TrajectoryPoint p;
      p.viewpoint = point[0].get<std::string>();
      if (point.size() > 1) p.heading = point[1].get<double>();
      if (point.size() > 2) p.elevation = point[2].get<double>();
      t.points.push_back(std::move(p));
    }
    if (!seen.insert(t.instr_id).second) rr.fail("instr_id " + t.instr_id + " is given twice");
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace navforge
