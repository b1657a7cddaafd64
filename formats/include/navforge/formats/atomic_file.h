#pragma once
// Atomic output: write to "<path>.tmp-<pid>", fsync, rename over <path> on commit().
// An AtomicFile destroyed without commit() (an exception, an early return) removes its
// temporary, so a failed run leaves no output behind and never a torn file.
#include <cstdio>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace navforge {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t size);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // Flushes, fsyncs and renames into place. After it, the object is inert.
  void commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_path_;
  std::FILE* file_ = nullptr;
};

// Removes what AtomicFile leaves in `dir` when its process is killed mid-write ("<name>.tmp-<pid>"
// files); returns how many. Call it only when no process is writing into `dir` any more (a
// dataset's last step, once every shard is there).
size_t remove_stale_temporaries(const std::string& dir);

// A whole folder, atomically: fill(tmp) writes into "<dir>.tmp-<pid>", which is renamed to dir
// when fill returns and removed if it throws. dir must not exist (InputError).
void write_folder_atomic(const std::string& dir, const std::function<void(const std::string& tmp)>& fill);

// The whole file in one call.
void write_file_atomic(const std::string& path, std::string_view contents);

// Reads a whole file; InputError naming the path when it cannot.
std::string read_file(const std::string& path);
// The file's lines, split on '\n' (a final newline ends the last line; '\r' is kept).
std::vector<std::string> read_lines(const std::string& path);

}  // namespace navforge
