#include "navforge/formats/error.h"

namespace navforge {

std::string format_error(const std::string& file, const std::string& record, const std::string& what) {
  std::string out;
  if (!file.empty()) out += file + ": ";
  if (!record.empty()) out += record + ": ";
  return out + what;
}

InputError::InputError(std::string file, std::string record, const std::string& what)
    : std::runtime_error(format_error(file, record, what)),
      file_(std::move(file)),
      record_(std::move(record)),
      message_(what) {}

}  // namespace navforge
