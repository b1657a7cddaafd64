#pragma once
// Errors every stage reports the same way.
//
// InputError is the user's fault (bad file, bad record, impossible options): the tool prints
// "<file>: <record>: <what>" and exits 1. Anything else that escapes is an internal error: exit 2.
#include <stdexcept>
#include <string>

namespace navforge {

class InputError : public std::runtime_error {
 public:
  // file: the path the problem is in ("" when it is about options); record: which record
  // ("record 12 (path_id 6250)", "byte 1043", "" when the whole file is at fault).
  InputError(std::string file, std::string record, const std::string& what);
  const std::string& file() const { return file_; }
  const std::string& record() const { return record_; }
  const std::string& message() const { return message_; }  // what is wrong, without file and record

 private:
  std::string file_, record_, message_;
};

// "file: record: what" with empty parts left out.
std::string format_error(const std::string& file, const std::string& record, const std::string& what);

}  // namespace navforge
