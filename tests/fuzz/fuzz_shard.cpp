// The safetensors reader (every shard, checkpoint and feature file navforge opens): mapped,
// validated, every tensor's bytes touched.
#include "fuzz_util.h"
#include "navforge/formats/shard.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  const std::string f = fuzz::scratch_file("input.safetensors", data, size);
  fuzz::refusals_are_input_errors([&] {
    ShardReader r(f);
    uint8_t sum = 0;
    for (const std::string& name : r.names()) {
      const TensorView& t = r.tensor(name);
      for (size_t i = 0; i < t.bytes; i += 61) sum ^= t.data[i];
      if (t.rows() > 0 && t.bytes) sum ^= *t.row(t.rows() - 1);
    }
    for (auto& [k, v] : r.metadata()) sum ^= uint8_t(k.size() + v.size());
    (void)sum;
  });
  return 0;
}
