// A dataset folder built from the input: parts separated by "\n@@\n"; the first is manifest.json,
// the others are written under the names a feature store, a triplet set and pre-training shards
// use. Each kind of reader opens the folder and, when it accepts it, reads every record.
#include "fuzz_util.h"
#include "navforge/features/feature_store.h"
#include "navforge/formats/manifest.h"
#include "navforge/corpus/pretrain_reader.h"
#include "navforge/corpus/triplet_set.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  const std::string text(reinterpret_cast<const char*>(data), size), sep = "\n@@\n";
  const std::string dir = fuzz::scratch_folder("dataset");
  static const char* names[] = {"features-00000.safetensors", "triplets-00000.safetensors", "pretrain-00000.safetensors",
                                "instructions.safetensors", "features-00001.safetensors"};
  size_t at = 0;
  for (int part = 0; part < 6; ++part) {
    size_t next = text.find(sep, at);
    const std::string piece = text.substr(at, next == std::string::npos ? std::string::npos : next - at);
    const std::string name = part == 0 ? "manifest.json" : names[part - 1];
    fuzz::scratch_file("dataset/" + name, reinterpret_cast<const uint8_t*>(piece.data()), piece.size());
    if (next == std::string::npos) break;
    at = next + sep.size();
  }
  fuzz::refusals_are_input_errors([&] { verify_dataset(dir, true); });
  fuzz::refusals_are_input_errors([&] {
    FeatureStore s(dir, true);
    std::vector<float> row(size_t(s.info().views) * size_t(s.info().dim));
    for (size_t i = 0; i < s.size(); ++i) s.get(i, row.data());
  });
  fuzz::refusals_are_input_errors([&] {
    TripletSet t(dir, true);
    for (int64_t i = 0; i < t.size(); ++i) (void)t.get(i);
  });
  fuzz::refusals_are_input_errors([&] {
    PretrainReader r(dir, "", ReaderOptions{}, true);
    std::vector<int32_t> tokens(size_t(r.max_length()));
    for (int64_t i = 0; i < r.size(); ++i) {
      (void)r.triplet(i);
      r.tokens(i, tokens.data());
    }
  });
  return 0;
}
