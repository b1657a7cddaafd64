#include "navforge/nn/torch_io.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <functional>
#include <map>

#include <nlohmann/json.hpp>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/parallel.h"

extern "C" void openblas_set_num_threads(int) __attribute__((weak));
extern "C" int openblas_get_num_threads() __attribute__((weak));

namespace navforge {

void set_torch_threads(int threads) {
  threads = std::max(1, threads);
  if (openblas_set_num_threads) {
    openblas_set_num_threads(threads);
    torch::set_num_threads(1);
  } else {
    torch::set_num_threads(threads);  // another BLAS: let libtorch share out the threads
  }
}

ScopedBlasThreads::ScopedBlasThreads(int n) {
  if (openblas_set_num_threads && openblas_get_num_threads) {
    saved_ = openblas_get_num_threads();
    openblas_set_num_threads(n);
  }
}

ScopedBlasThreads::~ScopedBlasThreads() {
  if (saved_ > 0) openblas_set_num_threads(saved_);
}

torch::Device parse_device(const std::string& name) {
  if (name == "cpu") return torch::kCPU;
  if (name.rfind("cuda", 0) == 0) {
    if (!torch::cuda::is_available()) throw OptionError("device", "this libtorch has no CUDA device");
    return torch::Device(name);
  }
  throw OptionError("device", "'" + name + "' is not cpu or cuda[:N]");
}

std::string param_key(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }

void add_tensor(ShardWriter& w, const std::string& name, const torch::Tensor& t) {
  auto c = t.detach().to(torch::kCPU).to(torch::kFloat).contiguous();
  std::vector<int64_t> shape(c.sizes().begin(), c.sizes().end());
  w.add(name, DType::F32, shape, c.data_ptr<float>(), size_t(c.numel()) * 4);
}

void copy_into(const ShardReader& r, const std::string& name, torch::Tensor dst) {
  if (!r.has(name)) throw InputError(r.path(), name, "missing from the checkpoint");
  const TensorView& v = r.tensor(name);
  std::vector<int64_t> want(dst.sizes().begin(), dst.sizes().end());
  if (v.dtype != DType::F32 || v.shape != want)
    throw InputError(r.path(), name, "shape or dtype does not fit the model");
  auto src = torch::from_blob(const_cast<uint8_t*>(v.data), dst.sizes(), torch::kFloat);
  torch::NoGradGuard ng;
  dst.copy_(src);
}

double optimizer_step(torch::optim::Optimizer& optimizer, torch::nn::Module& model, const torch::Tensor& loss, double clip) {
  optimizer.zero_grad();
  loss.backward();
  torch::nn::utils::clip_grad_norm_(model.parameters(), clip);
  optimizer.step();
  return loss.item<double>();
}

double measured_gflops(const std::function<void()>& call, double flop_per_call, int calls_per_round,
                       torch::Device device) {
  call();  // warm-up: allocations, packing buffers, lazy initialisation
  double best = 0;
  for (int r = 0; r < 5; ++r) {
    if (device.is_cuda()) torch::cuda::synchronize();
    const double t0 = now_seconds();
    for (int i = 0; i < calls_per_round; ++i) call();
    if (device.is_cuda()) torch::cuda::synchronize();
    best = std::max(best, calls_per_round * flop_per_call / (now_seconds() - t0) / 1e9);
  }
  return best;
}

double measured_gemm_gflops(torch::Device device) {
  auto a = torch::randn({1024, 1024}).to(device), b = torch::randn({1024, 1024}).to(device);
  return measured_gflops([&] { a.matmul(b); }, 2.0 * 1024 * 1024 * 1024, 4, device);
}

double measured_linear_gflops(int64_t m, int64_t k, int64_t n, torch::Device device) {
  torch::NoGradGuard no_grad;
  auto x = torch::randn({m, k}).to(device), w = torch::randn({n, k}).to(device), b = torch::randn({n}).to(device);
  const double flop = 2.0 * double(m) * double(k) * double(n);
  const int calls = int(std::clamp(4e8 / flop, 1.0, 1000.0));  // ~0.4 GFLOP a round
  return measured_gflops([&] { torch::linear(x, w, b); }, flop, calls, device);
}

void add_rng_state(ShardWriter& w) {
  auto rng = at::detail::getDefaultCPUGenerator().get_state();
  w.add("rng.torch_cpu", DType::U8, {rng.numel()}, rng.data_ptr<uint8_t>(), size_t(rng.numel()));
}

void restore_rng_state(const ShardReader& r) {
  const TensorView& g = r.tensor("rng.torch_cpu");
  auto st = torch::from_blob(const_cast<uint8_t*>(g.data), {int64_t(g.bytes)}, torch::kUInt8).clone();
  at::Generator gen = at::detail::getDefaultCPUGenerator();
  gen.set_state(st);
}

void add_parameters(ShardWriter& w, torch::nn::Module& model) {
  for (auto& p : model.named_parameters()) add_tensor(w, "model." + p.key(), p.value());
}

void copy_parameters(const ShardReader& r, torch::nn::Module& model) {
  for (auto& p : model.named_parameters()) copy_into(r, "model." + p.key(), p.value());
}

namespace {
// What differs between the optimizers: the state type and the names in the checkpoint.
template <class Optimizer>
struct OptimizerNames;
template <>
struct OptimizerNames<torch::optim::Adam> {
  using State = torch::optim::AdamParamState;
  static constexpr const char* prefix = "adam";
};
template <>
struct OptimizerNames<torch::optim::AdamW> {
  using State = torch::optim::AdamWParamState;
  static constexpr const char* prefix = "adamw";
};

template <class Optimizer>
void add_state(ShardWriter& w, torch::nn::Module& model, Optimizer& optimizer) {
  using Names = OptimizerNames<Optimizer>;
  const std::string prefix = Names::prefix;
  std::map<std::string, int64_t> steps;
  for (auto& p : model.named_parameters()) {
    auto it = optimizer.state().find(param_key(p.value()));
    if (it == optimizer.state().end()) continue;
    auto& s = static_cast<typename Names::State&>(*it->second);
    add_tensor(w, prefix + "." + p.key() + ".exp_avg", s.exp_avg());
    add_tensor(w, prefix + "." + p.key() + ".exp_avg_sq", s.exp_avg_sq());
    steps[p.key()] = s.step();
  }
  w.set_metadata(prefix + "_steps", nlohmann::json(steps).dump());
  add_rng_state(w);
}

template <class Optimizer>
void restore_state(const ShardReader& r, torch::nn::Module& model, Optimizer& optimizer) {
  using Names = OptimizerNames<Optimizer>;
  const std::string prefix = Names::prefix, field = prefix + "_steps";
  if (!r.has("rng.torch_cpu")) throw InputError(r.path(), "", "has no optimizer state to resume from (a 'best' checkpoint?)");
  nlohmann::json steps = parse_json_text(r.metadata(field), r.path());
  if (!steps.is_object()) throw InputError(r.path(), field, "is not an object of step counts");
  // Integers; speaker checkpoints before version 2 and follower checkpoints before version 3
  // wrote them as decimal strings.
  for (auto it = steps.begin(); it != steps.end(); ++it) {
    if (!it->is_string()) continue;
    const std::string text = it->get_ref<const std::string&>();
    if (text.empty() || text.size() > 18 || text.find_first_not_of("0123456789") != std::string::npos)
      throw InputError(r.path(), field + "." + it.key(), "is not a step count");
    *it = std::stoll(text);
  }
  const RecordReader counts(r.path(), field, steps);
  for (auto& p : model.named_parameters()) {
    if (!steps.contains(p.key())) continue;
    auto s = std::make_unique<typename Names::State>();
    s->step(counts.integer_in(p.key().c_str(), 0, int64_t(1) << 62));
    auto m = torch::zeros_like(p.value()), v = torch::zeros_like(p.value());
    copy_into(r, prefix + "." + p.key() + ".exp_avg", m);
    copy_into(r, prefix + "." + p.key() + ".exp_avg_sq", v);
    s->exp_avg(m);
    s->exp_avg_sq(v);
    optimizer.state()[param_key(p.value())] = std::move(s);
  }
  restore_rng_state(r);
}
}  // namespace

void add_optimizer_state(ShardWriter& w, torch::nn::Module& model, torch::optim::Adam& optimizer) {
  add_state(w, model, optimizer);
}
void add_optimizer_state(ShardWriter& w, torch::nn::Module& model, torch::optim::AdamW& optimizer) {
  add_state(w, model, optimizer);
}
void restore_optimizer_state(const ShardReader& r, torch::nn::Module& model, torch::optim::Adam& optimizer) {
  restore_state(r, model, optimizer);
}
void restore_optimizer_state(const ShardReader& r, torch::nn::Module& model, torch::optim::AdamW& optimizer) {
  restore_state(r, model, optimizer);
}

void set_checkpoint_header(ShardWriter& w, const std::string& schema, int version, const CheckpointHeader& h) {
  std::string vocab;
  for (auto& word : h.vocab) vocab += word + "\n";
  w.set_metadata("schema", schema);
  w.set_metadata("schema_version", std::to_string(version));
  w.set_metadata("config", h.config.dump());
  w.set_metadata("vocab", vocab);
  w.set_metadata("iteration", std::to_string(h.iteration));
  w.set_metadata("extra", h.extra.dump());
}

CheckpointHeader read_checkpoint_header(const ShardReader& r, const std::string& schema, int oldest, int newest,
                                        const std::string& what) {
  if (r.metadata("schema") != schema)
    throw InputError(r.path(), "", "not a " + what + " checkpoint (schema '" + r.metadata("schema") + "')");
  bool supported = false;
  for (int v = oldest; v <= newest; ++v) supported = supported || r.metadata("schema_version") == std::to_string(v);
  if (!supported)
    throw InputError(r.path(), "", what + " checkpoint version " + r.metadata("schema_version") + " is not supported");
  CheckpointHeader h;
  try {
    h.config = parse_ordered_json_text(r.metadata("config"), r.path(), "config");
    const std::string v = r.metadata("vocab");
    for (size_t at = 0; at < v.size();) {
      size_t nl = v.find('\n', at);
      if (nl == std::string::npos) nl = v.size();
      h.vocab.push_back(v.substr(at, nl - at));
      at = nl + 1;
    }
    h.iteration = std::stoll(r.metadata("iteration"));
    h.extra = parse_ordered_json_text(r.metadata("extra"), r.path(), "extra");
  } catch (const std::exception& e) {
    throw InputError(r.path(), "metadata", std::string("checkpoint description is damaged: ") + e.what());
  }
  return h;
}

std::string resumed_training_log(const std::string& path, const std::string& header, int64_t start) {
  if (start == 0 || !std::filesystem::exists(path)) return header;
  std::string log;
  for (auto& line : read_lines(path)) {
    if (line.empty()) continue;
    if (std::isdigit(static_cast<unsigned char>(line[0])) && std::stoll(line) > start) continue;
    log += line + "\n";
  }
  return log;
}

}  // namespace navforge
