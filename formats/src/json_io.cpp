#include "navforge/formats/json_io.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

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

void append_json_string(std::string& out, std::string_view s) {
  static const char* hex = "0123456789abcdef";
  out += '"';
  size_t run = 0;  // copy unescaped stretches in one go
  for (size_t i = 0; i < s.size(); ++i) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c != '"' && c != '\\') continue;
    out.append(s.data() + run, i - run);
    run = i + 1;
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default: out += "\\u00"; out += hex[c >> 4]; out += hex[c & 15];
    }
  }
  out.append(s.data() + run, s.size() - run);
  out += '"';
}

void append_json_double(std::string& out, double x) {
  if (!std::isfinite(x)) throw std::invalid_argument("JSON cannot hold a non-finite number");
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  (void)ec;
  out.append(buf, end);
  bool has_point = false;
  for (char* p = buf; p != end; ++p) has_point |= (*p == '.' || *p == 'e');
  if (!has_point) out += ".0";
}

void append_json_int(std::string& out, int64_t x) {
  char buf[24];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  (void)ec;
  out.append(buf, end);
}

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
