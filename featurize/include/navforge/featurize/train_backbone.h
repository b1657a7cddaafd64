#pragma once
// train-backbone: a ResNet trained on the synthetic world's own views, with the labels the
// generator knows (view_labels.h): the room type the view looks into, the object categories it
// shows, the wall pattern it faces. No pre-trained weights can be downloaded on these machines;
// a backbone trained on the world is navforge's stand-in for ImageNet pre-training (docs/featurize.md).
//
// The views are rendered exactly as featurize renders them (MatterSim's 36 views of the skyboxes
// at --width × --height, resized and cropped by the same preprocessing), so the saved trunk
// (torchvision's state-dict names: featurize --model reads it) sees at featurize time what it saw
// in training. With --freeze-trunk the trunk (--init, or a random torchvision initialisation) is
// kept as it is and only the three linear heads are trained on its pooled features: a linear
// probe of that trunk.
#include <cstdint>
#include <string>
#include <vector>

#include "navforge/featurize/backbone.h"
#include "navforge/formats/manifest.h"

namespace navforge {

struct BackboneTrainOptions {
  std::string connectivity, images, houses;  // mesh-graph's, render-skyboxes' and make-houses' folders
  std::vector<std::string> train_scans, val_scans;
  int view_w = 128, view_h = 96;
  double vfov_deg = 60;
  BackboneOptions preprocessing;  // the input size, crop and normalisation (its model is unused)
  int depth = 18;                 // resnet18 or resnet34
  std::string init;               // a torchvision ResNet state dict to start from; "" = random
  bool freeze_trunk = false;      // train the heads only (a linear probe)
  int views_per_viewpoint = 36;   // the first n of a seeded shuffle of each viewpoint's 36
  int epochs = 3, batch = 32;
  double lr = 1e-3;
  // "constant", or "cosine": Adam's rate decayed over the run's steps as lr * (1 + cos(pi * step / steps)) / 2.
  std::string lr_schedule = "constant";
  bool hflip = false;  // mirror a seeded half of each batch's views left-right (every label is unchanged by it)
  uint64_t seed = 0;
  int threads = 1;
  std::string device = "cpu";
  std::string output;  // the trunk and heads, .safetensors
};

struct LabelScores {
  size_t views = 0;
  double room_accuracy = 0, room_majority = 0;  // top-1; the most frequent training class's rate
  double wall_accuracy = 0, wall_majority = 0;  // on the views whose centre is a wall
  double category_f1 = 0;                       // micro F1 of the categories at p > 0.5
  double category_majority_f1 = 0;              // of predicting every category the training views show half the time or more
  double category_map = 0, category_chance_map = 0;  // mean average precision over the categories present; a random ranking's (the positive rate)
};

// "room type 0.341 (majority 0.187), wall pattern ..., categories F1 ... mAP ... (chance ...)": one line's worth.
std::string describe_scores(const LabelScores& s);

struct BackboneTrainReport {
  size_t train_views = 0, val_views = 0;
  std::vector<double> epoch_loss;
  LabelScores train, val;
  double seconds = 0;
};

// Trains and writes options.output (atomically). InputError naming the file or the option for bad input.
BackboneTrainReport train_backbone(const BackboneTrainOptions& options);

// A linear probe of a feature store (probe-features): how well its features tell the labels above
// on held-out houses. Every stored viewpoint of the scans, all 36 views, each labelled by
// ViewLabeller at the store's own view geometry (its image size and vfov); the three linear heads
// are trained (Adam, full passes of `batch` views) on the training scans' views and scored on the
// val scans'. With orientation_only the store's features are replaced by each view's 128-d
// orientation (EnvDrop's interleaved layout, headings from the viewpoint's heading 0): the rate a
// model gets from where a view points, without seeing.
struct FeatureProbeOptions {
  std::string connectivity, houses, features;  // mesh-graph's and make-houses' folders, a feature store
  std::vector<std::string> train_scans, val_scans;
  bool orientation_only = false;
  int epochs = 30, batch = 256;
  double lr = 3e-3;
  uint64_t seed = 0;
  int threads = 1;
};
// The generator's labels as a feature store (label-features): each view's room type (one-hot, 14),
// wall pattern (one-hot, 7; zeros when the centre ray meets no wall) and object categories
// (multi-hot, 57), for every viewpoint of the store `like`, at its view geometry and in its key
// order. What a perfect recogniser of those labels would give a follower: an upper bound on what a
// backbone trained on them can bring, not a backbone.
// With predict_with (a train-backbone file whose trunk made `like`), the labels are instead that
// backbone's predictions from each stored view: its heads applied to the view's feature, softmax
// for room type and wall pattern, sigmoid for each category. The same layout: a follower reads what
// the backbone recognised in a view rather than the 512 numbers it recognised it from.
// With pool_room_types, each view's numbers are followed by its viewpoint's room type: the mean of
// the room-type block over the viewpoint's 36 views (view_room_types().size() more numbers, the same
// for every view of a viewpoint). The room a viewpoint is in is what an instruction names ("stop in
// the kitchen"), and a backbone tells it better from the whole panorama than from one view.
struct LabelFeaturesOptions {
  std::string connectivity, houses, like;  // mesh-graph's and make-houses' folders, a store of the same viewpoints
  std::string predict_with;                // "" = the generator's labels; else a train-backbone .safetensors
  bool pool_room_types = false;
  int threads = 1;
  std::string output;  // the store folder (written as <output>.partial, then renamed)
};
int label_feature_dim(bool pool_room_types = false);  // view_room_types(), view_wall_patterns() and view_categories()
                                                      // together, then the viewpoint's room types when pooled
// Returns the viewpoints written. InputError naming the scan's file when a key's scan or viewpoint is missing.
size_t write_label_features(const LabelFeaturesOptions& options, Provenance provenance);

struct FeatureProbeReport {
  size_t train_views = 0, val_views = 0;
  int dim = 0;  // the probed features' width
  LabelScores train, val;
};
FeatureProbeReport probe_features(const FeatureProbeOptions& options);

}  // namespace navforge
