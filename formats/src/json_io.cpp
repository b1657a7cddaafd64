#include "navforge/formats/json_io.h"

#include <cmath>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"

namespace navforge {

nlohmann::json parse_json_text(const std::string& text, const std::string& path) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based past the offending character; a truncated file fails at its end.
    std::string why = e.byte >= text.size() ? "truncated or incomplete JSON" : "malformed JSON";
    throw InputError(path, "byte " + std::to_string(e.byte), why + " (" + e.what() + ")");
  }
}

nlohmann::json parse_json_file(const std::string& path) { return parse_json_text(read_file(path), path); }

std::string json_type_name(const nlohmann::json& j) { return j.type_name(); }

RecordReader::RecordReader(const std::string& file, std::string record, const nlohmann::json& j)
    : file_(file), record_(std::move(record)), j_(j) {
  if (!j_.is_object()) fail("expected an object, found " + json_type_name(j_));
}

void RecordReader::fail(const std::string& what) const { throw InputError(file_, record_, what); }

const nlohmann::json& RecordReader::field(const char* key) const {
  auto it = j_.find(key);
  if (it == j_.end()) fail(std::string("field '") + key + "' is missing");
  return *it;
}

std::string RecordReader::string(const char* key) const {
  const auto& v = field(key);
  if (!v.is_string()) fail(std::string("field '") + key + "' must be a string, found " + json_type_name(v));
  return v.get<std::string>();
}

double RecordReader::number(const char* key) const {
  const auto& v = field(key);
  if (!v.is_number()) fail(std::string("field '") + key + "' must be a number, found " + json_type_name(v));
  double x = v.get<double>();
  if (!std::isfinite(x)) fail(std::string("field '") + key + "' is not finite");
  return x;
}

int64_t RecordReader::integer(const char* key) const {
  const auto& v = field(key);
  if (!v.is_number_integer())
    fail(std::string("field '") + key + "' must be an integer, found " + json_type_name(v));
  return v.get<int64_t>();
}

bool RecordReader::boolean(const char* key) const {
  const auto& v = field(key);
  if (!v.is_boolean()) fail(std::string("field '") + key + "' must be a boolean, found " + json_type_name(v));
  return v.get<bool>();
}

const nlohmann::json& RecordReader::array(const char* key) const {
  const auto& v = field(key);
  if (!v.is_array()) fail(std::string("field '") + key + "' must be an array, found " + json_type_name(v));
  return v;
}

}  // namespace navforge
