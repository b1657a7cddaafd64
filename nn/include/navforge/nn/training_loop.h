#pragma once
// The loop every trainer runs (train-speaker, train-follower, pretrain). A trainer supplies one
// optimizer step, the training columns of its log rows, a validation and its checkpoints; the loop
// owns the rest, the same way for all of them:
//
// - the iterations [start, stop) of a fresh run (start 0) or of a resumed one (start: the
//   checkpoint's iteration), so a run stopped and resumed does what the straight run does;
// - a progress line on stderr every log_every iterations: "<tool>: <unit> N/T loss L[, extra],
//   S s, ETA E s" (the loss averaged since the last log row, seconds since the loop began);
// - every val_every iterations and at the last one: the validation ("<tool>: <unit> N: shown"),
//   a row of train_log.tsv, the best checkpoint when the validation says so and the last one;
// - train_log.tsv: a header, then "<N>\t<training columns>\t<validation columns>\t<seconds>"
//   rows (validation columns left empty where there was none), written atomically after each
//   validation; a resumed run keeps the rows up to its start (resumed_training_log).
#include <cstdint>
#include <string>
#include <vector>

namespace navforge {

struct TrainingSchedule {
  int64_t start = 0;       // iterations done already (a resumed checkpoint's); 0 afresh
  int64_t iterations = 1;  // the run's length, T of the progress lines
  int64_t stop = 0;        // stop after this many instead (0: iterations), as a killed run would
  int64_t val_every = 1, log_every = 1;
  bool row_per_log = false;  // a log row at every progress line too, not only at validations
};

struct Validation {
  std::string columns;  // its train_log.tsv columns, tab-separated; empty: nothing was validated
  std::string shown;    // what the progress line says of it (empty: no line)
  bool best = false;    // the best so far: the best checkpoint is written
};

class Trainer {
 public:
  virtual ~Trainer() = default;
  // One optimizer step at iteration `it` (0-based); returns its loss.
  virtual double step(int64_t it) = 0;
  // A log row's training columns, over the iterations since the last row (mean_loss: their
  // loss's mean); a trainer with a window of its own resets it here.
  virtual std::string train_columns(double mean_loss) = 0;
  // What a progress line adds after the loss (rates, metrics); called before train_columns.
  virtual std::string progress() { return ""; }
  virtual Validation validate(int64_t done) = 0;
  // After each validation: the checkpoints of `done` iterations (the best one when best).
  virtual void save(int64_t done, bool best) = 0;
};

// The trainers' batches: epoch e visits the n samples in an order drawn from (seed, e), and
// iteration it takes the (it mod per_epoch)-th batch of its epoch's order, so a resumed run
// draws what the straight run draws. per_epoch = max(1, n / batch). A set smaller than a batch
// gives one batch a epoch: all n (kFewer) or n repeated to the batch's size (kWrap, EnvDrop's
// always-full batches).
class EpochBatches {
 public:
  enum class Short { kFewer, kWrap };
  EpochBatches(size_t n, int64_t batch, uint64_t seed, Short when_short);
  // The sample indices of iteration it's batch.
  std::vector<size_t> batch(int64_t it);

 private:
  size_t n_;
  int64_t batch_, per_epoch_;
  uint64_t seed_;
  Short short_;
  int64_t order_epoch_ = -1;
  std::vector<size_t> order_;
};

// x with `digits` decimals ("%.*f"): how log columns are written.
std::string fixed(double x, int digits);

// Runs the schedule; returns the last validation.
Validation run_training(const std::string& tool, const std::string& unit, const std::string& log_path,
                        const std::string& log_header, const TrainingSchedule& schedule, Trainer& trainer);

}  // namespace navforge
