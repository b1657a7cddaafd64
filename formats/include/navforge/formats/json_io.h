#pragma once
// JSON reading with errors that name the file and the record.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace navforge {

// Every JSON text navforge reads goes through these. Each failure is an InputError naming the
// file (and `record`, else the byte offset): a syntax error or a truncated text; a NUL byte
// anywhere (JSON has none, and nlohmann's parser would stop at it and accept what came before);
// arrays and objects nested deeper than kMaxJsonDepth (copying or printing a deeper value
// recurses and can overflow the stack); a number out of double range; trailing bytes other than
// whitespace. Duplicate keys: the last one wins, as in Python's json (MatterSim and every peer).
constexpr int kMaxJsonDepth = 64;
nlohmann::json parse_json_file(const std::string& path);
nlohmann::json parse_json_text(const std::string& text, const std::string& path_for_errors);
nlohmann::json parse_json_bytes(const char* data, size_t size, const std::string& path_for_errors,
                                const std::string& record = "");
// The same, keeping the keys' order (metadata that is written back).
nlohmann::ordered_json parse_ordered_json_text(const std::string& text, const std::string& path_for_errors,
                                               const std::string& record = "");
// The checks above that precede parsing (NUL bytes, nesting), for parsers other than nlohmann's.
void check_json_bytes(const char* data, size_t size, const std::string& path_for_errors, const std::string& record = "");
// A value for a message: its JSON, cut to at most `max` characters.
std::string json_excerpt(const nlohmann::json& j, size_t max = 60);

// Typed access to one record's fields. Every failure names file, record and field.
class RecordReader {
 public:
  RecordReader(const std::string& file, std::string record, const nlohmann::json& j);
  const nlohmann::json& field(const char* key) const;  // must exist
  bool has(const char* key) const { return j_.contains(key); }
  std::string string(const char* key) const;
  double number(const char* key) const;  // finite
  int64_t integer(const char* key) const;
  // An integer (a JSON integer, or a float with no fractional part) within [lo, hi].
  int64_t integer_in(const char* key, int64_t lo, int64_t hi) const;
  // Element `index` of the array field `key`, checked as integer_in (messages name "key[index]").
  int64_t integer_element_in(const char* key, size_t index, int64_t lo, int64_t hi) const;
  // A finite number within [lo, hi].
  double number_in(const char* key, double lo, double hi) const;
  bool boolean(const char* key) const;
  const nlohmann::json& array(const char* key) const;
  [[noreturn]] void fail(const std::string& what) const;
  const std::string& record() const { return record_; }

 private:
  int64_t checked_integer(const nlohmann::json& v, const std::string& name, int64_t lo, int64_t hi) const;
  const std::string& file_;
  std::string record_;
  const nlohmann::json& j_;
};

// N numbers in [lo, hi]: the value `v` found at `name` in record r, an array of N (an RGB triple,
// a point); the failure names r's file and record and `name`.
template <size_t N>
std::array<double, N> numbers_in(const RecordReader& r, const nlohmann::json& v, const std::string& name, double lo,
                                 double hi) {
  if (!v.is_array() || v.size() != N)
    r.fail("field '" + name + "' must be an array of " + std::to_string(N) + " numbers, found " + json_excerpt(v));
  std::array<double, N> out;
  for (size_t k = 0; k < N; ++k) {
    if (!v[k].is_number() || !(v[k].template get<double>() >= lo && v[k].template get<double>() <= hi))
      r.fail("field '" + name + "'[" + std::to_string(k) + "] = " + json_excerpt(v[k]) + " is not a number in [" +
             json_excerpt(lo) + ", " + json_excerpt(hi) + "]");
    out[k] = v[k].template get<double>();
  }
  return out;
}

// Fast JSON writing for the big community files (R2R paths, connectivity): a JSON string with
// the escapes JSON requires, and a double in its shortest round-trip form (always with a '.'
// or an exponent, so readers keep it a float, as Python's json.dump does).
void append_json_string(std::string& out, std::string_view s);
void append_json_double(std::string& out, double x);
void append_json_int(std::string& out, int64_t x);
// A value already written as JSON (a string quoted and escaped by append_json_string once, then
// copied into many records): the writers below take it where they take a string, and copy it.
struct JsonText {
  std::string_view json;
};
inline void append_json_string(std::string& out, JsonText already) { out += already.json; }

// "object", "array", "string", ... for messages.
std::string json_type_name(const nlohmann::json& j);

}  // namespace navforge
