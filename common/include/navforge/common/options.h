#pragma once
// The options that many tools share, spelled and explained once: every tool that has --threads,
// --device or --connectivity declares it here, so the name, the help text and the default's
// display are the same everywhere. (Options with a tool's own meaning -- --seed seeds different
// things in different tools -- stay with their tool.)
#include <string>

#include <CLI/CLI.hpp>

namespace navforge {

// Worker threads. Every stage's output is the same whatever the count, except libtorch trainings,
// whose float sums depend on it (docs/pretrain.md, docs/follower.md).
template <class Int>
CLI::Option* add_threads_option(CLI::App& app, Int* threads) {
  return app.add_option("--threads", *threads, "CPU threads")->capture_default_str();
}

// Where a libtorch model runs.
inline CLI::Option* add_device_option(CLI::App& app, std::string* device) {
  return app.add_option("--device", *device, "cpu or cuda[:N] (a CUDA build of libtorch)")->capture_default_str();
}

// The house graphs: Matterport3D's connectivity folder or mesh-graph's output (required).
inline CLI::Option* add_connectivity_option(CLI::App& app, std::string* folder) {
  return app.add_option("--connectivity", *folder, "folder of <scan>_connectivity.json files (Matterport3D's or mesh-graph's)")
      ->required();
}

// The EnvDrop LSTM's sizes and dropouts, which train-speaker and train-follower share (their
// model configs name the fields alike: hidden, word_embedding, dropout, feature_dropout).
template <class LstmConfig>
void add_lstm_model_options(CLI::App& app, LstmConfig* model) {
  app.add_option("--hidden", model->hidden, "decoder state size (encoder: half per direction)")->capture_default_str();
  app.add_option("--word-embedding", model->word_embedding, "word embedding size")->capture_default_str();
  app.add_option("--dropout", model->dropout, "dropout")->capture_default_str();
  app.add_option("--feature-dropout", model->feature_dropout, "dropout on the visual features")->capture_default_str();
}

}  // namespace navforge
