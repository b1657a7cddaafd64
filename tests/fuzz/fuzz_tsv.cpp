// The R2R release's feature TSV (ResNet-152-imagenet.tsv rows), imported into a store (2
// views a row keep the inputs small; the parser is the same for 36).
#include <filesystem>

#include "fuzz_util.h"
#include "navforge/features/r2r_tsv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  const std::string f = fuzz::scratch_file("features.tsv", data, size);
  const std::string store = fuzz::scratch_dir() + "/store";
  std::filesystem::remove_all(store);
  fuzz::refusals_are_input_errors([&] {
    import_r2r_tsv(f, store, DType::F16, "fuzz", 2, 4);
    FeatureStore s(store, true);
    std::vector<float> row(size_t(s.info().views) * size_t(s.info().dim));
    for (size_t i = 0; i < s.size(); ++i) s.get(i, row.data());
  });
  return 0;
}
