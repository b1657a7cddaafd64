#pragma once
// --resume: one rule for every trainer (train-speaker, train-follower, pretrain).
//   - It takes a run's last.safetensors, or the run's folder (then its last.safetensors).
//   - The checkpoint decides the model: a model option the command line also gives must equal the
//     checkpoint's value, or the tool stops with an error naming both (a silently ignored
//     `--hidden 256` on a hidden-512 run trained at 512).
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace navforge {

CLI::Option* add_resume_option(CLI::App& app, std::string* path);

// A command-line flag and the key of the checkpoint's `config` metadata (JSON) it sets. value:
// what the flag sets that key to when that is not the flag's own text (a preset such as
// pretrain's --config tiny sets hidden 64); "" for the flag's text.
struct ResumeCheckedOption {
  std::string flag, config_key, value = {};  // a default: {flag, key} stays a whole initializer (-Wextra)
};

// After parsing, before training: with --resume given, resolves *path (a folder -> its
// last.safetensors; InputError naming the folder if it has none) and compares every flag of
// `checked` that the command line gave with the checkpoint's config (numbers numerically, strings
// exactly; InputError naming the checkpoint, the key and both values). Without --resume, nothing.
void check_resume_options(const CLI::App& app, std::string* path, const std::vector<ResumeCheckedOption>& checked);

}  // namespace navforge
