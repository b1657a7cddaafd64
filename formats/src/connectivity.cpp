#include "navforge/formats/connectivity.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <unordered_map>

#include <nlohmann/json.hpp>
#include <optional>
#include <simdjson.h>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"

namespace navforge {
namespace fs = std::filesystem;

namespace {
// Poses and heights are metres in a building's frame; anything past this is a damaged file (a
// coordinate of 1e308 would turn every distance into infinity).
constexpr double kMaxCoordinate = 100000;

// Checks that hold whatever parser read the file: unique ids, one entry per viewpoint in
// every array, a symmetric `unobstructed`.
void validate(const Connectivity& c, const std::string& file) {
  const size_t n = c.viewpoints.size();
  std::unordered_map<std::string, size_t> index;
  auto rec = [&](size_t i) { return "viewpoint " + std::to_string(i) + " (" + c.viewpoints[i].image_id + ")"; };
  for (size_t i = 0; i < n; ++i) {
    const Viewpoint& v = c.viewpoints[i];
    if (v.image_id.empty()) throw InputError(file, rec(i), "image_id is empty");
    auto [it, fresh] = index.emplace(v.image_id, i);
    if (!fresh) throw InputError(file, rec(i), "duplicate image_id, first at viewpoint " + std::to_string(it->second));
    for (size_t k = 0; k < 16; ++k)
      if (!(std::abs(v.pose[k]) <= kMaxCoordinate))
        throw InputError(file, rec(i), "pose[" + std::to_string(k) + "] = " + std::to_string(v.pose[k]) +
                                           " is not a coordinate within " + std::to_string(int(kMaxCoordinate)) + " m");
    if (!(std::abs(v.height) <= kMaxCoordinate))
      throw InputError(file, rec(i), "height " + std::to_string(v.height) + " is not within " +
                                         std::to_string(int(kMaxCoordinate)) + " m");
    for (auto [key, arr] : {std::pair{"visible", &v.visible}, std::pair{"unobstructed", &v.unobstructed}})
      if (arr->size() != n)
        throw InputError(file, rec(i), std::string(key) + " has " + std::to_string(arr->size()) + " entries for " +
                                           std::to_string(n) + " viewpoints");
  }
  for (size_t i = 0; i < n; ++i)
    for (size_t k = i + 1; k < n; ++k)
      if (c.viewpoints[i].unobstructed[k] != c.viewpoints[k].unobstructed[i])
        throw InputError(file, rec(i),
                         "unobstructed is not symmetric: [" + std::to_string(i) + "][" + std::to_string(k) +
                             "] = " + (c.viewpoints[i].unobstructed[k] ? "true" : "false") + " but [" +
                             std::to_string(k) + "][" + std::to_string(i) + "] (" + c.viewpoints[k].image_id +
                             ") = " + (c.viewpoints[k].unobstructed[i] ? "true" : "false"));
}

// The fast path: simdjson, for well-formed files (all of them, in practice). Any syntax or
// type problem, or a key given twice in a viewpoint, returns nullopt, and the careful path below
// finds and names the problem (or, for a duplicate key, takes the last value, as every parser
// here and Python's json do: json_io.h).
std::optional<Connectivity> parse_fast(const std::string& text, const std::string& scan) {
  namespace dom = simdjson::dom;
  thread_local dom::parser parser;
  dom::element doc;
  dom::array items;
  if (parser.parse(text.data(), text.size()).get(doc) || doc.get_array().get(items)) return std::nullopt;
  Connectivity c;
  c.scan = scan;
  c.viewpoints.reserve(items.size());
  for (dom::element item : items) {
    dom::object obj;
    if (item.get_object().get(obj)) return std::nullopt;
    std::set<std::string_view> keys;
    for (auto field : obj)
      if (!keys.insert(field.key).second) return std::nullopt;
    Viewpoint v;
    std::string_view id;
    dom::array pose, visible, unobstructed;
    if (obj["image_id"].get_string().get(id) || obj["pose"].get_array().get(pose) ||
        obj["included"].get_bool().get(v.included) || obj["visible"].get_array().get(visible) ||
        obj["unobstructed"].get_array().get(unobstructed) || obj["height"].get_double().get(v.height) ||
        pose.size() != 16)
      return std::nullopt;
    v.image_id = id;
    size_t k = 0;
    for (dom::element x : pose)
      if (x.get_double().get(v.pose[k++])) return std::nullopt;
    for (auto [arr, out] : {std::pair{&visible, &v.visible}, std::pair{&unobstructed, &v.unobstructed}}) {
      out->reserve(arr->size());
      for (dom::element x : *arr) {
        bool b;
        if (x.get_bool().get(b)) return std::nullopt;
        out->push_back(b);
      }
    }
    c.viewpoints.push_back(std::move(v));
  }
  return c;
}

// The careful path: every field checked, every problem named with its viewpoint.
Connectivity parse_careful(const std::string& text, const std::string& file, const std::string& scan) {
  nlohmann::json j = parse_json_text(text, file);
  if (!j.is_array()) throw InputError(file, "", "a connectivity file is a JSON array, found " + json_type_name(j));
  Connectivity c;
  c.scan = scan;
  c.viewpoints.resize(j.size());
  for (size_t i = 0; i < j.size(); ++i) {
    std::string rec = "viewpoint " + std::to_string(i);
    if (j[i].is_object() && j[i].contains("image_id") && j[i]["image_id"].is_string())
      rec += " (" + j[i]["image_id"].get<std::string>() + ")";
    RecordReader r(file, rec, j[i]);
    Viewpoint& v = c.viewpoints[i];
    v.image_id = r.string("image_id");
    const auto& pose = r.array("pose");
    if (pose.size() != 16) r.fail("pose must have 16 numbers, has " + std::to_string(pose.size()));
    for (size_t k = 0; k < 16; ++k) {
      if (!pose[k].is_number()) r.fail("pose[" + std::to_string(k) + "] is not a number");
      v.pose[k] = pose[k].get<double>();
    }
    v.included = r.boolean("included");
    v.height = r.number("height");
    for (auto [key, out] : {std::pair{"visible", &v.visible}, std::pair{"unobstructed", &v.unobstructed}}) {
      const auto& a = r.array(key);
      for (size_t k = 0; k < a.size(); ++k) {
        if (!a[k].is_boolean()) r.fail(std::string(key) + "[" + std::to_string(k) + "] must be a boolean");
        out->push_back(a[k].get<bool>());
      }
    }
  }
  return c;
}
}  // namespace

Connectivity parse_connectivity(const std::string& text, const std::string& file, const std::string& scan) {
  std::optional<Connectivity> c = parse_fast(text, scan);
  if (!c) c = parse_careful(text, file, scan);
  validate(*c, file);
  return std::move(*c);
}

Connectivity parse_connectivity_careful(const std::string& text, const std::string& file, const std::string& scan) {
  Connectivity c = parse_careful(text, file, scan);
  validate(c, file);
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
  std::vector<std::string> scans;
  for (std::string line : read_lines(file)) {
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

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::vector<std::string> select_scans(const std::string& dir, const std::string& scans_csv, const std::string& scans_file,
                                      const std::string& excluded_csv, const std::string& excluded_file) {
  std::vector<std::string> scans = split_commas(scans_csv);
  if (!scans_file.empty()) {
    auto more = read_scan_list(scans_file);
    scans.insert(scans.end(), more.begin(), more.end());
  }
  if (scans.empty()) scans = list_scans(dir);
  std::set<std::string> excluded;
  for (auto& s : split_commas(excluded_csv)) excluded.insert(s);
  if (!excluded_file.empty())
    for (auto& s : read_scan_list(excluded_file)) excluded.insert(s);
  std::set<std::string> seen;
  std::vector<std::string> kept;
  for (auto& s : scans)
    if (!excluded.count(s) && seen.insert(s).second) kept.push_back(s);
  if (kept.empty()) throw InputError("", "options", "no scans selected (after exclusions)");
  return kept;
}

}  // namespace navforge
