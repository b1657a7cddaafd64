// Feature store benchmark at Matterport3D size: 10,567 viewpoints x [36, 2048], F16 (1.56 GB).
// Prints the time to open, resident memory after opening and after lookups, the random-lookup
// rate, and the sequential read bandwidth beside the machine's memcpy bandwidth measured here.
//   bench-feature-store --dir /tmp/nf-store [--viewpoints 10567] [--dim 2048] [--f32] [--keep]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "navforge/common/tool.h"
#include "navforge/features/feature_store.h"
#include "navforge/formats/random.h"
#include "navforge/sampler/house_graph.h"

using namespace navforge;

namespace {
// Resident memory of one kind from /proc/self/status, MB: "RssAnon" is what the process owns,
// "RssFile" the mapped page cache (clean, shared, reclaimable).
double resident_mb(const std::string& kind) {
  std::ifstream f("/proc/self/status");
  std::string key;
  double kb = 0;
  while (f >> key) {
    if (key == kind + ":") { f >> kb; break; }
    std::getline(f, key);
  }
  return kb / 1e3;
}

double memcpy_gbps() {
  const size_t n = size_t(512) << 20;
  std::vector<char> a(n, 1), b(n, 0);
  double best = 0;
  for (int r = 0; r < 3; ++r) {
    double t = now_seconds();
    std::memcpy(b.data(), a.data(), n);
    best = std::max(best, double(n) / (now_seconds() - t) / 1e9);
  }
  return best + 0 * b[n / 2];
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Benchmark of the feature store at Matterport3D size.", "bench-feature-store"};
  std::string dir = "/tmp/navforge-bench-store";
  int viewpoints = 10567, dim = 2048;
  bool f32 = false, keep = false;
  std::string conn;
  app.add_option("--dir", dir, "scratch folder for the store")->capture_default_str();
  app.add_option("--viewpoints", viewpoints)->capture_default_str();
  app.add_option("--dim", dim)->capture_default_str();
  app.add_flag("--f32", f32, "float32 instead of float16");
  app.add_flag("--keep", keep, "keep the store afterwards");
  app.add_option("--connectivity", conn, "key the store by these graphs' included viewpoints (so other stages "
                                         "can use it), instead of --viewpoints made-up keys");
  return tool_main(app, argc, argv, [&] {
    std::filesystem::remove_all(dir);
    FeatureStoreInfo info;
    info.dim = dim;
    info.dtype = f32 ? DType::F32 : DType::F16;
    std::vector<std::pair<std::string, std::string>> scan_vps;
    if (!conn.empty()) {
      for (const HouseGraph& g : load_graphs(conn, list_scans(conn), 2))
        for (int v = 0; v < g.size(); ++v)
          if (g.included(v)) scan_vps.emplace_back(g.scan(), g.id(v));
      viewpoints = int(scan_vps.size());
    }
    std::vector<float> feat(size_t(36) * size_t(dim));
    double t0 = now_seconds();
    {
      FeatureStoreWriter w(dir, info);
      for (int v = 0; v < viewpoints; ++v) {
        // A sparse pattern in [0, 1): finite in float16, so the store is usable as a stand-in (prevalent.mk).
        for (size_t k = 0; k < feat.size(); k += 97) feat[k] = float((size_t(v) * 31 + k) % 997) / 997.0f;
        char vp[40];
        std::snprintf(vp, sizeof vp, "%032x", v * 2654435761u);
        if (conn.empty()) w.add("scan" + std::to_string(v % 90), vp, feat.data());
        else w.add(scan_vps[size_t(v)].first, scan_vps[size_t(v)].second, feat.data());
      }
      w.finish({});
    }
    double t_write = now_seconds() - t0;
    const double gb = double(viewpoints) * 36 * dim * dtype_size(info.dtype) / 1e9;

    double anon0 = resident_mb("RssAnon"), file0 = resident_mb("RssFile");
    t0 = now_seconds();
    FeatureStore store(dir);
    double t_open = now_seconds() - t0;
    double anon_open = resident_mb("RssAnon"), file_open = resident_mb("RssFile");

    const auto& keys = store.keys();
    Rng rng(1);
    double sum = 0;
    // Memory follows what is touched: 500 lookups map about 5% of the store.
    for (int i = 0; i < 500; ++i) {
      store.get(keys[rng.below(keys.size())], feat.data());
      sum += feat[0];
    }
    double anon_some = resident_mb("RssAnon"), file_some = resident_mb("RssFile");
    const int lookups = 20000;
    t0 = now_seconds();
    for (int i = 0; i < lookups; ++i) {
      store.get(keys[rng.below(keys.size())], feat.data());
      sum += feat[0];
    }
    double t_random = now_seconds() - t0;

    t0 = now_seconds();
    for (const auto& k : keys) {
      store.get(k, feat.data());
      sum += feat[1];
    }
    double t_seq = now_seconds() - t0;
    double bw = memcpy_gbps();

    std::printf("feature store: %d viewpoints x [36, %d] %s = %.2f GB on disk (page cache warm)\n", viewpoints, dim,
                dtype_name(info.dtype), gb);
    std::printf("  write:               %.2f s (%.2f GB/s)\n", t_write, gb / t_write);
    std::printf("  open:                %.3f s; owned memory +%.1f MB, mapped page cache +%.1f MB (index of %zu keys)\n",
                t_open, anon_open - anon0, file_open - file0, store.size());
    std::printf("  after 500 lookups:   owned memory +%.1f MB; mapped page cache +%.1f MB (%.0f%% of the store, in the\n"
                "                       kernel's page-cache folios around each 147 KB record)\n",
                anon_some - anon0, file_some - file0, 100 * (file_some - file0) / (gb * 1e3));
    const double record_gb = 36.0 * dim * dtype_size(info.dtype) / 1e9;
    std::printf("  random lookups:      %.0f /s ([36, %d] into float32 each) = %.2f GB/s of stored bytes\n",
                lookups / t_random, dim, lookups / t_random * record_gb);
    std::printf("  sequential read:     %.2f GB/s of stored bytes (converted to float32)\n", gb / t_seq);
    std::printf("  memcpy bandwidth:    %.2f GB/s; sequential read / memcpy = %.2f, random lookups / memcpy = %.2f\n", bw,
                gb / t_seq / bw, lookups / t_random * record_gb / bw);
    std::printf("  (checksum %g)\n", sum);
    if (!keep) std::filesystem::remove_all(dir);
  });
}
