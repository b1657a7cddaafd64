#include "navforge/formats/json_io.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"

namespace navforge {

void check_json_bytes(const char* data, size_t size, const std::string& path, const std::string& record) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < size; ++i) {
    const char c = data[i];
    if (c == '\0')
      throw InputError(path, record.empty() ? "byte " + std::to_string(i) : record,
                       "a NUL byte at offset " + std::to_string(i) + " (JSON has none)");
    if (in_string) {
      if (c == '\\') ++i;  // an escape: the next byte is not a quote; a NUL there is caught by the parser
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        throw InputError(path, record.empty() ? "byte " + std::to_string(i) : record,
                         "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

namespace {
template <class Json>
Json parse_checked(const char* data, size_t size, const std::string& path, const std::string& record) {
  check_json_bytes(data, size, path, record);
  try {
    return Json::parse(data, data + size);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based past the offending character; a truncated file fails at its end.
    std::string why = e.byte >= size ? "truncated or incomplete JSON" : "malformed JSON";
    throw InputError(path, record.empty() ? "byte " + std::to_string(e.byte) : record, why + " (" + e.what() + ")");
  } catch (const nlohmann::json::exception& e) {  // e.g. a number out of double range (1e999)
    throw InputError(path, record.empty() ? "JSON" : record, std::string("unreadable JSON value (") + e.what() + ")");
  }
}
}  // namespace

nlohmann::json parse_json_bytes(const char* data, size_t size, const std::string& path, const std::string& record) {
  return parse_checked<nlohmann::json>(data, size, path, record);
}

nlohmann::ordered_json parse_ordered_json_text(const std::string& text, const std::string& path, const std::string& record) {
  return parse_checked<nlohmann::ordered_json>(text.data(), text.size(), path, record);
}

nlohmann::json parse_json_text(const std::string& text, const std::string& path) {
  return parse_json_bytes(text.data(), text.size(), path);
}

std::string json_excerpt(const nlohmann::json& j, size_t max) {
  std::string s = j.dump();
  if (s.size() > max) s = s.substr(0, max) + "...";
  return s;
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

// The checks of integer() and integer_in() on any value of the record, `name` saying which
// (a field, or an element "rooms[1]" of an array field).
int64_t RecordReader::checked_integer(const nlohmann::json& v, const std::string& name, int64_t lo, int64_t hi) const {
  int64_t x;
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!(d == std::floor(d)) || !(d >= double(lo) && d <= double(hi)))
      fail("field '" + name + "' = " + v.dump() + " is not an integer in [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]");
    x = int64_t(d);
  } else {
    if (!v.is_number_integer()) fail("field '" + name + "' must be an integer, found " + json_type_name(v));
    if (v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(INT64_MAX))
      fail("field '" + name + "' = " + v.dump() + " is past the largest integer (2^63 - 1)");
    x = v.get<int64_t>();
  }
  if (x < lo || x > hi)
    fail("field '" + name + "' = " + v.dump() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

int64_t RecordReader::integer(const char* key) const {
  const auto& v = field(key);
  if (!v.is_number_integer()) fail(std::string("field '") + key + "' must be an integer, found " + json_type_name(v));
  return checked_integer(v, key, INT64_MIN, INT64_MAX);
}

int64_t RecordReader::integer_in(const char* key, int64_t lo, int64_t hi) const {
  return checked_integer(field(key), key, lo, hi);
}

int64_t RecordReader::integer_element_in(const char* key, size_t index, int64_t lo, int64_t hi) const {
  const nlohmann::json& a = array(key);
  const std::string name = std::string(key) + "[" + std::to_string(index) + "]";
  if (index >= a.size()) fail("field '" + name + "' is missing (the array has " + std::to_string(a.size()) + ")");
  return checked_integer(a[index], name, lo, hi);
}

double RecordReader::number_in(const char* key, double lo, double hi) const {
  const double x = number(key);
  if (!(x >= lo && x <= hi))
    fail(std::string("field '") + key + "' = " + field(key).dump() + " is outside [" + json_excerpt(lo) + ", " +
         json_excerpt(hi) + "]");
  return x;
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
