#include "navforge/nn/training_loop.h"

#include <algorithm>
#include <cstdio>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/random.h"
#include "navforge/nn/torch_io.h"

namespace navforge {

EpochBatches::EpochBatches(size_t n, int64_t batch, uint64_t seed, Short when_short)
    : n_(n), batch_(batch), per_epoch_(std::max<int64_t>(1, int64_t(n) / std::max<int64_t>(1, batch))), seed_(seed),
      short_(when_short) {}

std::vector<size_t> EpochBatches::batch(int64_t it) {
  const int64_t epoch = it / per_epoch_;
  if (epoch != order_epoch_) {
    order_.resize(n_);
    for (size_t i = 0; i < n_; ++i) order_[i] = i;
    Rng rng(hash_combine(seed_, uint64_t(epoch)));
    shuffle(order_, rng);
    order_epoch_ = epoch;
  }
  const size_t first = size_t(it % per_epoch_) * size_t(batch_);
  std::vector<size_t> out;
  if (n_ == 0) return out;
  const size_t size = short_ == Short::kWrap ? size_t(batch_) : std::min(n_, first + size_t(batch_)) - first;
  for (size_t k = 0; k < size; ++k) out.push_back(order_[(first + k) % n_]);
  return out;
}

std::string fixed(double x, int digits) {
  char s[64];
  std::snprintf(s, sizeof s, "%.*f", digits, x);
  return s;
}

Validation run_training(const std::string& tool, const std::string& unit, const std::string& log_path,
                        const std::string& log_header, const TrainingSchedule& s, Trainer& trainer) {
  if (s.iterations < 1 || s.val_every < 1 || s.log_every < 1 || s.start < 0 || s.stop < 0)
    throw InputError("", "options", "the iterations, the validation interval and the log interval must be positive");
  const int64_t stop = s.stop > 0 ? std::min(s.stop, s.iterations) : s.iterations;
  const int64_t columns = 1 + std::count(log_header.begin(), log_header.end(), '\t');
  std::string log = resumed_training_log(log_path, log_header, s.start);
  const double t0 = now_seconds();
  double loss_sum = 0;
  int64_t loss_n = 0;
  Validation last;
  auto row = [&](int64_t done, const Validation* v) {
    std::string r = std::to_string(done) + "\t" + trainer.train_columns(loss_sum / double(std::max<int64_t>(1, loss_n)));
    if (v && !v->columns.empty()) r += "\t" + v->columns;
    for (int64_t c = 1 + std::count(r.begin(), r.end(), '\t'); c < columns - 1; ++c) r += "\t";
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "\t%.1f\n", now_seconds() - t0);
    log += r + seconds;
    loss_sum = 0;
    loss_n = 0;
  };
  for (int64_t it = s.start; it < stop; ++it) {
    loss_sum += trainer.step(it);
    ++loss_n;
    const int64_t done = it + 1;
    const bool validate_now = done % s.val_every == 0 || done == stop;
    if (done % s.log_every == 0 || (validate_now && s.row_per_log)) {
      const double dt = now_seconds() - t0;
      const std::string extra = trainer.progress();
      std::fprintf(stderr, "%s: %s %lld/%lld loss %.4f%s%s, %.2f s, ETA %.0f s\n", tool.c_str(), unit.c_str(),
                   (long long)done, (long long)s.iterations, loss_sum / double(std::max<int64_t>(1, loss_n)),
                   extra.empty() ? "" : ", ", extra.c_str(), dt, dt / double(done - s.start) * double(stop - done));
      if (s.row_per_log && !validate_now) row(done, nullptr);
    }
    if (!validate_now) continue;
    last = trainer.validate(done);
    if (!last.shown.empty())
      std::fprintf(stderr, "%s: %s %lld: %s%s\n", tool.c_str(), unit.c_str(), (long long)done, last.shown.c_str(),
                   last.best ? " (best so far)" : "");
    row(done, &last);
    trainer.save(done, last.best);
    write_file_atomic(log_path, log);
  }
  return last;
}

}  // namespace navforge
