#pragma once
// What every libtorch stage shares: CPU threads, devices, and moving tensors in and out of
// safetensors checkpoints (docs/formats.md).
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "navforge/formats/shard.h"

namespace navforge {

// The largest size a model configuration read from a checkpoint may give (a vocabulary, a layer
// width, a count of layers): far above every model navforge trains, far below int's limit.
constexpr int64_t kMaxModelSize = 1 << 20;

// CPU threads for training: `threads` for the BLAS (OpenBLAS keeps its own pool) and one for
// libtorch's OpenMP elementwise work. Two pools on the same cores spin against each other: with
// both at 2 on this 2-core machine speaker decoding ran at 90 instructions/s, with this split at
// 131 (bench-speaker, paper size), and GEMM itself is not slowed.
void set_torch_threads(int threads);

// Sets OpenBLAS's thread count for a scope (nothing with another BLAS): workers that each run
// whole batches use one BLAS thread apiece.
class ScopedBlasThreads {
 public:
  explicit ScopedBlasThreads(int n);
  ~ScopedBlasThreads();
  ScopedBlasThreads(const ScopedBlasThreads&) = delete;
  ScopedBlasThreads& operator=(const ScopedBlasThreads&) = delete;

 private:
  int saved_ = 0;
};

// "cpu" or "cuda[:N]"; InputError naming --device when this libtorch has no such device.
torch::Device parse_device(const std::string& name);

// A stable key for a parameter tensor (the optimizers' state maps are keyed by it).
std::string param_key(const torch::Tensor& p);
// The tensor as F32 (moved to the CPU) into a checkpoint.
void add_tensor(ShardWriter& w, const std::string& name, const torch::Tensor& t);
// A checkpoint's F32 tensor into dst (same shape, any device); InputError naming the file and
// the tensor when it is missing or does not fit.
void copy_into(const ShardReader& r, const std::string& name, torch::Tensor dst);

// One optimizer step on `loss` with the gradients' norm clipped to `clip` (the speaker's and the
// follower's update): zero, backward, clip, step. Returns the loss's value.
double optimizer_step(torch::optim::Optimizer& optimizer, torch::nn::Module& model, const torch::Tensor& loss, double clip);

// GFLOP/s of `call` (flop_per_call each), the best of 5 rounds of calls_per_round calls after
// one warm-up call, synchronised on a CUDA device: the timer the two below and benchmarks share.
double measured_gflops(const std::function<void()>& call, double flop_per_call, int calls_per_round,
                       torch::Device device = torch::kCPU);
// The best of a few 1024 x 1024 float32 products on this device, GFLOP/s: what benchmarks
// compare a model's FLOP rate with.
double measured_gemm_gflops(torch::Device device = torch::kCPU);
// The same for a layer's product at a model's own shape: x [m, k] times a Linear's weight
// [n, k], transposed, plus its bias (torch::linear), the best of a few rounds. Small products run
// far below the 1024² rate; a model made of them cannot run faster than this.
double measured_linear_gflops(int64_t m, int64_t k, int64_t n, torch::Device device = torch::kCPU);

// The CPU generator's state, saved into and restored from a checkpoint ("rng.torch_cpu").
void add_rng_state(ShardWriter& w);
void restore_rng_state(const ShardReader& r);

// A module's parameters as "model.<name>" F32 tensors, and back (InputError naming the file and
// tensor when one is missing or does not fit).
void add_parameters(ShardWriter& w, torch::nn::Module& model);
void copy_parameters(const ShardReader& r, torch::nn::Module& model);
// The optimizer's state for exact resumes, one encoding for every model: "<opt>.<name>.exp_avg" and
// ".exp_avg_sq" F32 tensors, the step counts as metadata "<opt>_steps" (JSON {name: steps}), and
// the CPU RNG state, with <opt> "adam" or "adamw". The optimizer is over `model`'s parameters
// (in any number of groups); restoring checks every count and tensor (InputError naming them).
void add_optimizer_state(ShardWriter& w, torch::nn::Module& model, torch::optim::Adam& optimizer);
void add_optimizer_state(ShardWriter& w, torch::nn::Module& model, torch::optim::AdamW& optimizer);
void restore_optimizer_state(const ShardReader& r, torch::nn::Module& model, torch::optim::Adam& optimizer);
void restore_optimizer_state(const ShardReader& r, torch::nn::Module& model, torch::optim::AdamW& optimizer);

// A training log (TSV, a header then one row per logged iteration) to continue after a resume
// from iteration `start`: the file's rows up to `start` (a killed run may have logged more), or
// just the header when starting afresh or when there is no file.
std::string resumed_training_log(const std::string& path, const std::string& header, int64_t start);

// The metadata every model checkpoint of a vocabulary carries (the speaker's, the follower's):
// schema and schema_version, config (JSON), vocab (one word a line), iteration, extra (JSON).
struct CheckpointHeader {
  nlohmann::ordered_json config;
  std::vector<std::string> vocab;
  int64_t iteration = 0;
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
};
void set_checkpoint_header(ShardWriter& w, const std::string& schema, int version, const CheckpointHeader& h);
// InputError naming the file when its schema is not `schema` ("not a <what> checkpoint"), its
// version not in oldest..newest, or the metadata does not parse.
CheckpointHeader read_checkpoint_header(const ShardReader& r, const std::string& schema, int oldest, int newest,
                                        const std::string& what);

}  // namespace navforge
