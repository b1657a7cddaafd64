// train-follower: R2R-format instructions + house graphs + a feature store -> the EnvDrop follower.
#include <thread>

#include "navforge/common/resume_option.h"
#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/follower/training.h"
#include "navforge/formats/error.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Train the EnvDrop follower by imitation of the shortest-path teacher (teacher or student forcing),\n"
               "optionally with EnvDrop's A2C loss; language input from scratch, PREVALENT's word features or its encoder.\n"
               "Writes DIR/best.safetensors (best validation SR), DIR/last.safetensors (for --resume), DIR/vocab.txt\n"
               "and DIR/train_log.tsv.",
               "train-follower"};
  FollowerTrainOptions o;
  std::string language = "embedding";
  o.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  add_connectivity_option(app, &o.connectivity);
  app.add_option("--train", o.train_file, "R2R-format training instructions")->required();
  app.add_option("--aug", o.aug_files, "R2R-format augmentation instructions (e.g. synth-instructions output)");
  app.add_option("--aug-mixing", o.aug_mixing,
                 "pool (--train and --aug episodes drawn as one pool), alternate (EnvDrop's: a --train batch, then an "
                 "--aug batch) or first (Speaker-Follower's: --aug alone for --aug-iterations, then --train alone)")
      ->capture_default_str();
  app.add_option("--aug-iterations", o.aug_iterations, "with --aug-mixing first: the --aug iterations (0: half)")
      ->capture_default_str();
  app.add_option("--val", o.val_file, "R2R-format validation file (SR/SPL every --val-every)");
  app.add_option("--val-episodes", o.val_episodes, "validate on the first N instructions (0: all)")->capture_default_str();
  app.add_option("--features", o.store, "feature store (default: orientation features only)");
  app.add_option("--vocab", o.vocab_file, "vocabulary file (train_vocab.txt); default: built from --train");
  app.add_option("--min-count", o.min_count, "least count of a word in the built vocabulary")->capture_default_str();
  app.add_option("-o,--output", o.output_dir, "output folder")->required();
  add_resume_option(app, &o.resume);
  app.add_option("--language", language,
                 "embedding (learned from scratch), features (PREVALENT word features from `encode`) or prevalent "
                 "(the PREVALENT encoder, fine-tuned)")->capture_default_str();
  app.add_option("--train-features", o.train_features, "features: `encode` output of --train");
  app.add_option("--aug-features", o.aug_features, "features: `encode` output of each --aug file, in order");
  app.add_option("--val-features", o.val_features, "features: `encode` output of --val");
  app.add_option("--prevalent", o.prevalent_checkpoint, "prevalent: the pretrain checkpoint the encoder starts from");
  app.add_option("--bert-vocab", o.bert_vocab, "prevalent: bert-base-uncased vocab.txt (the checkpoint's)");
  app.add_option("--feedback", o.feedback,
                 "sample (EnvDrop's: teacher-forced imitation x --ml-weight + A2C on a sampled rollout), teacher "
                 "(teacher-forced imitation) or student (imitation along sampled actions, R2R's seq2seq)")
      ->capture_default_str();
  app.add_flag("--a2c", o.a2c, "teacher, student: add EnvDrop's A2C loss on a sampled rollout (imitation x --ml-weight)");
  app.add_option("--ml-weight", o.ml_weight, "with A2C: the imitation loss's weight")->capture_default_str();
  app.add_option("--gamma", o.gamma, "with A2C: the discount")->capture_default_str();
  app.add_option("--entropy-weight", o.entropy_weight, "with A2C: the entropy bonus")->capture_default_str();
  app.add_flag("--blind", o.blind, "read the store's features as zeros (does vision matter?)");
  app.add_option("--iterations", o.iterations, "training iterations (batches)")->capture_default_str();
  app.add_option("--batch", o.batch, "episodes per batch")->capture_default_str();
  app.add_option("--max-steps", o.max_steps, "moves before an episode is cut")->capture_default_str();
  app.add_option("--lr", o.lr, "Adam learning rate")->capture_default_str();
  app.add_option("--clip", o.clip, "gradient norm clip")->capture_default_str();
  add_lstm_model_options(app, &o.model);
  app.add_option("--val-every", o.val_every, "iterations between validations and checkpoints")->capture_default_str();
  app.add_option("--log-every", o.log_every, "iterations between progress lines")->capture_default_str();
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  add_threads_option(app, &o.threads);
  add_device_option(app, &o.device);
  return tool_main(app, argc, argv, [&] {
    if (!follower_language_from_name(language, &o.model.language))
      throw InputError("", "--language", "'" + language + "' is not embedding, features or prevalent");
    check_resume_options(app, &o.resume, {{"--language", "language"}, {"--hidden", "hidden"},
                                          {"--word-embedding", "word_embedding"}, {"--dropout", "dropout"},
                                          {"--feature-dropout", "feature_dropout"}});
    const double best = train_follower(o);
    std::fprintf(stderr, "train-follower: done; best validation SR %.4f -> %s\n", best, o.output_dir.c_str());
  });
}
