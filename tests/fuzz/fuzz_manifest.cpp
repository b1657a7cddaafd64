// manifest.json of a dataset folder: read, then verified against the (absent) files.
#include "fuzz_util.h"
#include "navforge/formats/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  const std::string dir = fuzz::scratch_folder("dataset");
  fuzz::scratch_file("dataset/manifest.json", data, size);
  fuzz::refusals_are_input_errors([&] {
    const Manifest m = read_manifest(dir);
    (void)m.total_records();
  });
  fuzz::refusals_are_input_errors([&] { verify_dataset(dir, true); });
  return 0;
}
