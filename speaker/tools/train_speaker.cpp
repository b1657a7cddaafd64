// train-speaker: R2R-format training file(s) + house graphs (+ a feature store) -> speaker checkpoints.
#include <thread>

#include "navforge/common/agent_option.h"
#include "navforge/common/resume_option.h"
#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/speaker/training.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Train the EnvDrop speaker on R2R-format instructions (teacher forcing, Adam, gradient clipping).\n"
               "Writes DIR/best.safetensors (best validation BLEU-4), DIR/last.safetensors (for --resume),\n"
               "DIR/vocab.txt and DIR/train_log.tsv.",
               "train-speaker"};
  SpeakerTrainOptions o;
  o.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  add_connectivity_option(app, &o.connectivity);
  app.add_option("--train", o.train_file, "R2R-format training file")->required();
  app.add_option("--val", o.val_file, "R2R-format validation file (loss and BLEU-4 every --val-every)");
  app.add_option("--features", o.store, "feature store (default: orientation features only)");
  app.add_option("--vocab", o.vocab_file, "vocabulary file (train_vocab.txt); default: built from --train");
  app.add_option("--min-count", o.min_count, "least count of a word in the built vocabulary")->capture_default_str();
  app.add_option("-o,--output", o.output_dir, "output folder")->required();
  add_resume_option(app, &o.resume);
  app.add_option("--iterations", o.iterations, "training iterations (batches)")->capture_default_str();
  app.add_option("--batch", o.batch, "instructions per batch")->capture_default_str();
  app.add_option("--lr", o.lr, "Adam learning rate")->capture_default_str();
  app.add_option("--clip", o.clip, "gradient norm clip")->capture_default_str();
  add_lstm_model_options(app, &o.model);
  app.add_option("--val-every", o.val_every, "iterations between validations and checkpoints")->capture_default_str();
  app.add_option("--val-paths", o.val_paths, "validate on the first N paths (0: all)")->capture_default_str();
  app.add_option("--log-every", o.log_every, "iterations between progress lines")->capture_default_str();
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  add_threads_option(app, &o.threads);
  add_agent_option(app, &o.agent);
  add_device_option(app, &o.device);
  return tool_main(app, argc, argv, [&] {
    check_resume_options(app, &o.resume, {{"--hidden", "hidden"}, {"--word-embedding", "word_embedding"},
                                          {"--dropout", "dropout"}, {"--feature-dropout", "feature_dropout"}});
    const double best = train_speaker(o);
    std::fprintf(stderr, "train-speaker: done; best validation BLEU-4 %.4f -> %s\n", best, o.output_dir.c_str());
  });
}
