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

// OptionError: an impossible value of an option of a library function. `option` is the option's
// name in snake case, as the options structs and the Python module spell it ("per_shard",
// "hidden"), never a command-line flag: the library does not know the tools' flags. tool_main
// prints the tool's flag in its place ("--per-shard": the name with '-' for '_', where the tool has
// that flag, or the tool's own spelling).
class OptionError : public InputError {
 public:
  OptionError(const std::string& option, const std::string& what) : InputError("", option, what) {}
  const std::string& option() const { return record(); }
};

// Throws OptionError(option, "must be positive") unless value > 0 (NaN is not).
template <class T>
void require_positive(const char* option, T value) {
  if (!(value > 0)) throw OptionError(option, "must be positive");
}

// "file: record: what" with empty parts left out.
std::string format_error(const std::string& file, const std::string& record, const std::string& what);

}  // namespace navforge
