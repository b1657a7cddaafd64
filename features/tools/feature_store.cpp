// feature-store: import, export and inspect navforge feature stores.
#include <cstdio>

#include "navforge/common/tool.h"
#include "navforge/features/feature_store.h"
#include "navforge/features/hdf5_features.h"
#include "navforge/features/r2r_tsv.h"
#include "navforge/formats/error.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Import, export and inspect navforge feature stores (scan_vp -> [36, D]).", "feature-store"};
  app.require_subcommand(1);
  std::string tsv, store;
  bool fp16 = false;
  int64_t per_shard = 2048;
  std::string model = "r2r-tsv";
  auto* imp = app.add_subcommand("import-tsv", "R2R release TSV (e.g. ResNet-152-imagenet.tsv) -> new store");
  imp->add_option("tsv", tsv, "input TSV")->required();
  imp->add_option("-o,--output", store, "store folder to create")->required();
  imp->add_flag("--fp16", fp16, "store float16 (half the size) instead of float32");
  imp->add_option("--records-per-shard", per_shard, "viewpoints per shard")->capture_default_str();
  imp->add_option("--model", model, "what made the features, for the manifest")->capture_default_str();
  auto* exp = app.add_subcommand("export-tsv", "store -> R2R release TSV");
  exp->add_option("store", store, "store folder")->required();
  exp->add_option("-o,--output", tsv, "output TSV")->required();
  std::string h5;
  auto* imp5 = app.add_subcommand("import-hdf5", "HAMT/DUET HDF5 (\"<scan>_<viewpoint>\" -> [36, D]) -> new store");
  imp5->add_option("hdf5", h5, "input HDF5 file")->required();
  imp5->add_option("-o,--output", store, "store folder to create")->required();
  imp5->add_flag("--fp16", fp16, "store float16 (half the size) instead of float32");
  imp5->add_option("--records-per-shard", per_shard, "viewpoints per shard")->capture_default_str();
  imp5->add_option("--model", model, "what made the features, for the manifest")->capture_default_str();
  int logits = 0;
  imp5->add_option("--logits", logits, "each row ends with C classifier logits ([36, D + C], HAMT's MRC layout): "
                                       "keep them as the store's logits")->capture_default_str();
  Hdf5ExportOptions h5o;
  auto* exp5 = app.add_subcommand("export-hdf5", "store -> HAMT/DUET HDF5");
  exp5->add_option("store", store, "store folder")->required();
  exp5->add_option("-o,--output", h5, "output HDF5 file")->required();
  exp5->add_flag("--f64", h5o.f64, "float64 datasets, as HAMT's scripts write (default float32)");
  exp5->add_option("--gzip", h5o.gzip, "deflate level 1..9 (HAMT's files use 4); 0 = none")->capture_default_str();
  exp5->add_flag("--logits", h5o.logits, "rows [36, D + C]: the features, then the store's logits (HAMT/DUET MRC)");
  auto* info = app.add_subcommand("info", "describe a store and check it against its manifest");
  bool hash = false;
  info->add_option("store", store, "store folder")->required();
  info->add_flag("--hash", hash, "also check every shard's sha256");
  return tool_main(app, argc, argv, [&] {
    if (*imp) {
      import_r2r_tsv(tsv, store, fp16 ? DType::F16 : DType::F32, model, 36, per_shard);
      FeatureStore s(store);
      std::fprintf(stderr, "feature-store: %zu viewpoints x [%d, %d] %s -> %s\n", s.size(), s.info().views,
                   s.info().dim, dtype_name(s.info().dtype), store.c_str());
    } else if (*exp) {
      FeatureStore s(store);
      export_r2r_tsv(s, tsv);
    } else if (*imp5) {
      if (model == "r2r-tsv") model = "hdf5";
      import_hdf5(h5, store, fp16 ? DType::F16 : DType::F32, model, per_shard, logits);
      FeatureStore s(store);
      std::fprintf(stderr, "feature-store: %zu viewpoints x [%d, %d] %s -> %s\n", s.size(), s.info().views,
                   s.info().dim, dtype_name(s.info().dtype), store.c_str());
    } else if (*exp5) {
      FeatureStore s(store);
      export_hdf5(s, h5, h5o);
    } else {
      FeatureStore s(store, hash);
      const auto& i = s.info();
      std::printf("%s: %zu viewpoints, [%d, %d] %s, %d logits, %dx%d vfov %g, model %s, %zu skipped\n", store.c_str(),
                  s.size(), i.views, i.dim, dtype_name(i.dtype), i.logits, i.image_w, i.image_h, i.vfov, i.model.c_str(),
                  s.skipped().size());
    }
  });
}
