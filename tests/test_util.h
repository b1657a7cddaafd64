#pragma once
// Helpers the tests share: where the reference data is, temporary folders, running tools.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <filesystem>
#include <string>

#include "navforge/formats/error.h"

namespace navforge::test {

// NAVFORGE_SHARED, else ../shared beside the source tree. Empty when the data is absent.
inline std::string shared_dir() {
  const char* env = std::getenv("NAVFORGE_SHARED");
  std::string dir = env && *env ? env : std::string(NAVFORGE_SOURCE_DIR) + "/../shared";
  return std::filesystem::exists(dir + "/data/matterport/connectivity") ? dir : "";
}
inline std::string connectivity_dir() { return shared_dir() + "/data/matterport/connectivity"; }
inline std::string r2r_file(const std::string& split) { return shared_dir() + "/data/r2r/R2R_" + split + ".json"; }

// Skips the test when the shared data is missing, unless NAVFORGE_REQUIRE_SHARED=1 (CI), where
// its absence is a failure.
#define NAVFORGE_NEED_SHARED()                                                                  \
  do {                                                                                          \
    if (navforge::test::shared_dir().empty()) {                                                 \
      const char* req = std::getenv("NAVFORGE_REQUIRE_SHARED");                                 \
      if (req && std::string(req) == "1") FAIL() << "NAVFORGE_SHARED data required but missing"; \
      GTEST_SKIP() << "reference data not found: set NAVFORGE_SHARED to the shared folder";     \
    }                                                                                           \
  } while (0)

// A fresh empty folder under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("navforge-" + std::string(info->test_suite_name()) + "-" + info->name() + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

struct RunResult {
  int exit_code;
  std::string output;  // stdout and stderr together
};

// Runs a shell command, capturing its output.
inline RunResult run(const std::string& command) {
  std::string out;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline std::string tool(const std::string& name) { return std::string(NAVFORGE_BIN_DIR) + "/" + name; }

inline void write_text(const std::string& path, const std::string& text) {
  FILE* f = std::fopen(path.c_str(), "wb");
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
}

// Files in a folder (to check that a failed run left nothing behind).
inline int count_files(const std::filesystem::path& dir) {
  int n = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) (void)e, ++n;
  return n;
}

// The message of the InputError f throws, "(no error)" when it accepts its input.
template <class F> std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace navforge::test
