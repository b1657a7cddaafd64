// probe-features: a linear probe of a feature store on the world's view labels
// (navforge/featurize/train_backbone.h, docs/featurize.md): how well the features tell the room
// type a view looks into, the wall pattern it faces and the objects it shows, on held-out houses.
//   probe-features --connectivity G --houses H --features STORE --scans-file train.txt --val-scans-file unseen.txt
// --orientation-only: the views' orientation features instead (the rate without seeing).
#include <cstdio>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/formats/connectivity.h"
#include "navforge/featurize/train_backbone.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Linear probe of a feature store: room type, wall pattern and object categories of each view, trained on\n"
               "the training houses' views and scored on held-out houses'.",
               "probe-features"};
  FeatureProbeOptions o;
  std::string scans_file, val_scans_file;
  add_connectivity_option(app, &o.connectivity);
  app.add_option("--houses", o.houses, "make-houses' output folder (the labels and meshes)")->required();
  app.add_option("--features", o.features, "the feature store to probe")->required();
  app.add_option("--scans-file", scans_file, "the training houses, one scan a line")->required();
  app.add_option("--val-scans-file", val_scans_file, "held-out houses: scored, never selected on");
  app.add_flag("--orientation-only", o.orientation_only, "probe the views' 128-d orientation features, not the store's");
  app.add_option("--epochs", o.epochs, "passes over the training views")->capture_default_str();
  app.add_option("--batch", o.batch, "views a step")->capture_default_str();
  app.add_option("--lr", o.lr, "Adam's learning rate")->capture_default_str();
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  add_threads_option(app, &o.threads);
  return tool_main(app, argc, argv, [&] {
    o.train_scans = read_scan_list(scans_file);
    if (!val_scans_file.empty()) o.val_scans = read_scan_list(val_scans_file);
    const FeatureProbeReport r = probe_features(o);
    const char* what = o.orientation_only ? "orientation only" : o.features.c_str();
    std::printf("probe-features: %s (%d-d): train %zu views: %s\n", what, r.dim, r.train_views, describe_scores(r.train).c_str());
    if (r.val_views) std::printf("probe-features: %s (%d-d): held-out %zu views: %s\n", what, r.dim, r.val_views,
                                 describe_scores(r.val).c_str());
  });
}
