// label-features: the generator's view labels as a feature store (navforge/featurize/train_backbone.h,
// docs/featurize.md): the features a perfect recogniser of room type, wall pattern and objects would
// give a follower, for the viewpoints of an existing store. A bound on what seeing can bring.
//   label-features --connectivity G --houses H --like STORE -o LABEL_STORE
//   label-features --like STORE --predict-with backbone.safetensors -o PREDICTED   # what the backbone recognised
#include <cstdio>

#include "navforge/common/options.h"
#include "navforge/common/provenance_options.h"
#include "navforge/common/tool.h"
#include "navforge/featurize/train_backbone.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Write the synthetic world's view labels (room type, wall pattern, object categories) as a feature store\n"
               "of the viewpoints of another store: an upper bound for features learned from those labels.",
               "label-features"};
  LabelFeaturesOptions o;
  ProvenanceOptions recorded(app);
  recorded.add_option("--connectivity", o.connectivity, "folder of <scan>_connectivity.json files (mesh-graph's)");
  recorded.add_option("--houses", o.houses, "make-houses' output folder (the labels and meshes)");
  recorded.add_option("--predict-with", o.predict_with,
                      "a train-backbone file whose trunk made --like: write its heads' predictions (softmax room type and "
                      "wall pattern, sigmoid categories) instead of the generator's labels");
  recorded.add_flag("--pool-room-types", o.pool_room_types,
                    "after each view's labels, its viewpoint's room types: their mean over the viewpoint's 36 views (14 more "
                    "numbers a view)");
  recorded.add_option("--like", o.like, "a feature store: its viewpoints, in its order, at its view geometry")->required();
  add_threads_option(app, &o.threads);
  app.add_option("-o,--output", o.output, "the label store's folder")->required();
  return tool_main(app, argc, argv, [&] {
    const size_t n = write_label_features(o, recorded.provenance());
    std::fprintf(stderr, "label-features: %zu viewpoints, %d labels a view -> %s\n", n, label_feature_dim(o.pool_room_types), o.output.c_str());
  });
}
