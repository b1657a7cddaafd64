#pragma once
// The featurize stage: every included viewpoint of the chosen scans → its skybox → 36 views →
// CNN features → a feature store (docs/featurize.md).
//
// Work is cut into store shards of `per_shard` consecutive viewpoints (scans in the given
// order, viewpoints in connectivity-file order), so the store is the same however the work is
// split. Process `shard` of `num_shards` makes shards c with c % num_shards == shard, each
// written atomically into <output>.partial (PartialDataset). A shard already there from the same
// run (same options and inputs, recorded in its metadata) is kept, so a killed run resumes; the
// manifest is written by whichever process finds every shard present, which renames the folder
// to <output>: a store appears whole or not at all.
#include <cstdint>
#include <string>
#include <vector>

#include "navforge/featurize/backbone.h"
#include "navforge/formats/manifest.h"
#include "navforge/formats/shard.h"
#include "navforge/views/skybox.h"

namespace navforge {

struct FeaturizeOptions {
  std::string connectivity_dir;
  std::vector<std::string> scans;
  std::string images_dir;  // MatterSim's layout: <images_dir>/<scan>/matterport_skybox_images/
  SkyboxLayout layout = SkyboxLayout::kAuto;
  ViewGeometry view;
  BackboneOptions backbone;
  std::string model_name;  // what the store's manifest calls the model
  DType dtype = DType::F16;
  int per_shard = 64;
  bool skip_missing = false;  // leave out (and list) viewpoints whose images are missing or corrupt
  int shard = 0, num_shards = 1;
  bool finish = true;  // write the manifest when every shard is present (false: an MPI rank, before the others are done)
  int threads = 1;
  std::string output;
};

struct FeaturizeReport {
  int64_t viewpoints = 0;  // in the whole store
  int64_t computed = 0;    // featurized by this process now
  int64_t skipped = 0;     // left out by this process now
  int shards = 0, shards_written = 0, shards_reused = 0;
  bool complete = false;  // the manifest is written
  double render_seconds = 0, cnn_seconds = 0, seconds = 0;
};

// provenance: tool name and the options that determine the output; inputs are added here.
FeaturizeReport run_featurize(const FeaturizeOptions& o, Provenance provenance);

}  // namespace navforge
