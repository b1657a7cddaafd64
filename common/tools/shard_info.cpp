// shard-info: what a shard holds, and whether a dataset matches its manifest.
//   shard-info FILE.safetensors ...     header, metadata and tensors of each shard
//   shard-info --dataset DIR [--hash]   every shard of DIR against DIR/manifest.json
#include <cstdio>
#include <filesystem>

#include "navforge/common/tool.h"
#include "navforge/formats/error.h"
#include "navforge/formats/manifest.h"
#include "navforge/formats/shard.h"

using namespace navforge;

namespace {
void describe(const std::string& path) {
  ShardReader r(path);  // validates the whole header
  std::printf("%s: %zu bytes\n", path.c_str(), r.file_size());
  for (auto& [k, v] : r.metadata()) std::printf("  metadata %s = %s\n", k.c_str(), v.c_str());
  for (auto& name : r.names()) {
    const TensorView& t = r.tensor(name);
    std::string shape;
    for (size_t i = 0; i < t.shape.size(); ++i) shape += (i ? ", " : "") + std::to_string(t.shape[i]);
    std::printf("  tensor %s %s [%s] %zu bytes\n", name.c_str(), dtype_name(t.dtype), shape.c_str(), t.bytes);
  }
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Describe safetensors shards, or check a navforge dataset against its manifest.", "shard-info"};
  std::vector<std::string> files;
  std::string dataset;
  bool hash = false;
  app.add_option("files", files, "shard files");
  app.add_option("--dataset", dataset, "a dataset folder with manifest.json");
  app.add_flag("--hash", hash, "with --dataset, also check every shard's sha256");
  return tool_main(app, argc, argv, [&] {
    if (files.empty() && dataset.empty()) throw InputError("", "usage", "give shard files or --dataset DIR");
    for (auto& f : files) describe(f);
    if (!dataset.empty()) {
      const Manifest m = verify_dataset(dataset, hash);
      std::printf("%s: %s v%d, %zu shards, %lld records, %s\n", dataset.c_str(), m.schema.c_str(), m.schema_version,
                  m.shards.size(), (long long)m.total_records(),
                  hash ? "sizes, rows and sha256 of every listed file match" : "sizes and rows match");
    }
  });
}
