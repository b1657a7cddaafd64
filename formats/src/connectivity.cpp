#include "navforge/formats/connectivity.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"

namespace navforge {
namespace fs = std::filesystem;

Connectivity parse_connectivity(const std::string& text, const std::string& file, const std::string& scan) {
  nlohmann::json j = parse_json_text(text, file);
  if (!j.is_array()) throw InputError(file, "", "a connectivity file is a JSON array, found " + json_type_name(j));
  Connectivity c;
  c.scan = scan;
  const size_t n = j.size();
  c.viewpoints.resize(n);
  std::unordered_map<std::string, size_t> index;
  for (size_t i = 0; i < n; ++i) {
    std::string rec = "viewpoint " + std::to_string(i);
    if (j[i].is_object() && j[i].contains("image_id") && j[i]["image_id"].is_string())
      rec += " (" + j[i]["image_id"].get<std::string>() + ")";
    RecordReader r(file, rec, j[i]);
    Viewpoint& v = c.viewpoints[i];
    v.image_id = r.string("image_id");
    if (v.image_id.empty()) r.fail("image_id is empty");
    if (!index.emplace(v.image_id, i).second)
      r.fail("duplicate image_id, first at viewpoint " + std::to_string(index[v.image_id]));
    const auto& pose = r.array("pose");
    if (pose.size() != 16) r.fail("pose must have 16 numbers, has " + std::to_string(pose.size()));
    for (size_t k = 0; k < 16; ++k) {
      if (!pose[k].is_number() || !std::isfinite(pose[k].get<double>()))
        r.fail("pose[" + std::to_string(k) + "] is not a finite number");
      v.pose[k] = pose[k].get<double>();
    }
    v.included = r.boolean("included");
    v.height = r.number("height");
    for (const char* key : {"visible", "unobstructed"}) {
      const auto& a = r.array(key);
      if (a.size() != n)
        r.fail(std::string(key) + " has " + std::to_string(a.size()) + " entries for " + std::to_string(n) +
               " viewpoints");
      auto& out = std::string(key) == "visible" ? v.visible : v.unobstructed;
      out.resize(n);
      for (size_t k = 0; k < n; ++k) {
        if (!a[k].is_boolean()) r.fail(std::string(key) + "[" + std::to_string(k) + "] must be a boolean");
        out[k] = a[k].get<bool>();
      }
    }
  }
  for (size_t i = 0; i < n; ++i)
    for (size_t k = i + 1; k < n; ++k)
      if (c.viewpoints[i].unobstructed[k] != c.viewpoints[k].unobstructed[i])
        throw InputError(file, "viewpoint " + std::to_string(i) + " (" + c.viewpoints[i].image_id + ")",
                         "unobstructed is not symmetric: [" + std::to_string(i) + "][" + std::to_string(k) +
                             "] = " + (c.viewpoints[i].unobstructed[k] ? "true" : "false") + " but [" +
                             std::to_string(k) + "][" + std::to_string(i) + "] (" + c.viewpoints[k].image_id +
                             ") = " + (c.viewpoints[k].unobstructed[i] ? "true" : "false"));
  return c;
}

Connectivity read_connectivity(const std::string& file, const std::string& scan) {
  return parse_connectivity(read_file(file), file, scan);
}

std::string connectivity_to_json(const Connectivity& c) {
  std::string out = "[";
  for (size_t i = 0; i < c.viewpoints.size(); ++i) {
    const auto& v = c.viewpoints[i];
    nlohmann::ordered_json j;
    j["image_id"] = v.image_id;
    j["pose"] = v.pose;
    j["included"] = v.included;
    j["visible"] = v.visible;
    j["unobstructed"] = v.unobstructed;
    j["height"] = v.height;
    out += i ? ",\n" : "\n";
    out += j.dump();
  }
  return out + "\n]\n";
}

void write_connectivity(const std::string& file, const Connectivity& c) {
  write_file_atomic(file, connectivity_to_json(c));
}

std::string connectivity_file(const std::string& dir, const std::string& scan) {
  return (fs::path(dir) / (scan + "_connectivity.json")).string();
}

std::vector<std::string> read_scan_list(const std::string& file) {
  std::istringstream in(read_file(file));
  std::vector<std::string> scans;
  std::string line;
  while (std::getline(in, line)) {
    auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    line.erase(0, line.find_first_not_of(" \t\r"));
    line.erase(line.find_last_not_of(" \t\r") + 1);
    if (!line.empty()) scans.push_back(line);
  }
  return scans;
}

std::vector<std::string> list_scans(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "", "not a connectivity folder");
  std::string list = (fs::path(dir) / "scans.txt").string();
  if (fs::exists(list)) return read_scan_list(list);
  std::vector<std::string> scans;
  const std::string suffix = "_connectivity.json";
  for (auto& e : fs::directory_iterator(dir)) {
    std::string name = e.path().filename().string();
    if (name.size() > suffix.size() && name.ends_with(suffix)) scans.push_back(name.substr(0, name.size() - suffix.size()));
  }
  std::sort(scans.begin(), scans.end());
  if (scans.empty()) throw InputError(dir, "", "no *_connectivity.json files");
  return scans;
}

}  // namespace navforge
