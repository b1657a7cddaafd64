#pragma once
// JSON reading with errors that name the file and the record.
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace navforge {

// Parses a whole file; a syntax error or a truncated file becomes an InputError naming the
// file and the byte offset.
nlohmann::json parse_json_file(const std::string& path);
nlohmann::json parse_json_text(const std::string& text, const std::string& path_for_errors);

// Typed access to one record's fields. Every failure names file, record and field.
class RecordReader {
 public:
  RecordReader(const std::string& file, std::string record, const nlohmann::json& j);
  const nlohmann::json& field(const char* key) const;  // must exist
  bool has(const char* key) const { return j_.contains(key); }
  std::string string(const char* key) const;
  double number(const char* key) const;  // finite
  int64_t integer(const char* key) const;
  bool boolean(const char* key) const;
  const nlohmann::json& array(const char* key) const;
  [[noreturn]] void fail(const std::string& what) const;
  const std::string& record() const { return record_; }

 private:
  const std::string& file_;
  std::string record_;
  const nlohmann::json& j_;
};

// Fast JSON writing for the big community files (R2R paths, connectivity): a JSON string with
// the escapes JSON requires, and a double in its shortest round-trip form (always with a '.'
// or an exponent, so readers keep it a float, as Python's json.dump does).
void append_json_string(std::string& out, std::string_view s);
void append_json_double(std::string& out, double x);
void append_json_int(std::string& out, int64_t x);

// "object", "array", "string", ... for messages.
std::string json_type_name(const nlohmann::json& j);

}  // namespace navforge
