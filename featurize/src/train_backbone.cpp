#include "navforge/featurize/train_backbone.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <optional>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "navforge/formats/connectivity.h"
#include "navforge/formats/conventions.h"
#include "navforge/formats/error.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/random.h"
#include "navforge/formats/shard.h"
#include "navforge/features/feature_store.h"
#include "navforge/features/orientation.h"
#include "navforge/mesh/mesh.h"
#include "navforge/nn/resnet.h"
#include "navforge/nn/torch_io.h"
#include "navforge/views/skybox.h"
#include "navforge/world/view_labels.h"

namespace navforge {

namespace {
// Views at the network's input size (BGR uint8) with their labels (a feature probe keeps the
// labels only: no images).
struct ViewSet {
  std::vector<cv::Mat> images;
  std::vector<int64_t> room, wall;  // -100: none (libtorch's ignore index)
  std::vector<float> categories;    // views × categories, 0/1
};

// Appends one view's labels to s.
void add_labels(ViewSet& s, const ViewLabels& l) {
  s.room.push_back(l.room_type >= 0 ? l.room_type : -100);
  s.wall.push_back(l.wall_pattern >= 0 ? l.wall_pattern : -100);
  for (uint8_t x : l.categories) s.categories.push_back(float(x));
}

// The checks train-backbone and probe-features share.
void check_training_options(const std::vector<std::string>& train_scans, int epochs, int batch, double lr,
                            const std::string& lr_schedule = "constant") {
  if (lr_schedule != "constant" && lr_schedule != "cosine")
    throw OptionError("lr-schedule", "'" + lr_schedule + "' is not constant or cosine");
  if (train_scans.empty()) throw OptionError("train_scans", "no training scans");
  require_positive("epochs", epochs);
  require_positive("batch", batch);
  require_positive("lr", lr);
}

// A scan's house, the mesh written from it, and the labeller that reads both (it keeps references).
struct ScanLabeller {
  ScanLabeller(const std::string& houses, const std::string& scan)
      : house(read_house(house_file(houses, scan))), mesh(load_mesh(find_scan_mesh(houses, scan))), labeller(house, mesh) {}
  const House house;
  const TriangleMesh mesh;
  const ViewLabeller labeller;
};

ViewSet load_views(const BackboneTrainOptions& o, const std::vector<std::string>& scans) {
  ViewSet out;
  const size_t n_cat = view_categories().size();
  const ViewRenderer renderer(ViewGeometry{o.view_w, o.view_h, o.vfov_deg});
  for (const std::string& scan : scans) {
    const ScanLabeller labelled(o.houses, scan);
    const ViewLabeller& labeller = labelled.labeller;
    const Connectivity c = read_connectivity(connectivity_file(o.connectivity, scan), scan);
    std::vector<size_t> vps;
    for (size_t i = 0; i < c.viewpoints.size(); ++i)
      if (c.viewpoints[i].included) vps.push_back(i);
    // Per viewpoint in parallel (each its own seeded choice of views), joined in order.
    std::vector<ViewSet> per(vps.size());
    parallel_for(vps.size(), o.threads, [&](size_t k) {
      const Viewpoint& v = c.viewpoints[vps[k]];
      const Skybox sky = load_skybox(skybox_dir(o.images, scan), v.image_id, SkyboxLayout::kAuto);
      const std::vector<cv::Mat> views = renderer.render_views(sky, v.pose);
      const std::vector<ViewLabels> labels = labeller.label(v.pose, o.vfov_deg, double(o.view_w) / o.view_h);
      std::vector<int> order(kNumViews);
      std::iota(order.begin(), order.end(), 0);
      Rng rng(hash_combine(hash_string(scan, o.seed), uint64_t(vps[k])));
      shuffle(order, rng);
      ViewSet& s = per[k];
      for (int j = 0; j < std::min(36, o.views_per_viewpoint); ++j) {
        const int ix = order[size_t(j)];
        s.images.push_back(resize_and_crop_view(o.preprocessing, views[size_t(ix)]).clone());
        add_labels(s, labels[size_t(ix)]);
      }
    });
    for (auto& s : per) {
      out.images.insert(out.images.end(), s.images.begin(), s.images.end());
      out.room.insert(out.room.end(), s.room.begin(), s.room.end());
      out.wall.insert(out.wall.end(), s.wall.begin(), s.wall.end());
      out.categories.insert(out.categories.end(), s.categories.begin(), s.categories.end());
    }
  }
  if (out.categories.size() != out.images.size() * n_cat) throw std::logic_error("train-backbone: labels out of step");
  return out;
}

// Views [first, first + n) as a normalised NCHW batch on the device.
torch::Tensor batch_of(const BackboneOptions& pre, const ViewSet& s, const std::vector<size_t>& order, size_t first, size_t n,
                       torch::Device device) {
  const int h = s.images[0].rows, w = s.images[0].cols;
  torch::Tensor x = torch::empty({int64_t(n), 3, h, w});
  for (size_t i = 0; i < n; ++i) normalize_view(pre, s.images[order[first + i]], x[int64_t(i)].data_ptr<float>());
  return x.to(device);
}

// Rows order[first, first + n) as an index tensor.
torch::Tensor pick_indices(const std::vector<size_t>& order, size_t first, size_t n) {
  torch::Tensor idx = torch::empty({int64_t(n)}, torch::kInt64);
  for (size_t k = 0; k < n; ++k) idx[int64_t(k)] = int64_t(order[first + k]);
  return idx;
}
torch::Tensor pick_rows(const std::vector<int64_t>& v, const std::vector<size_t>& order, size_t first, size_t n) {
  torch::Tensor t = torch::empty({int64_t(n)}, torch::kInt64);
  for (size_t i = 0; i < n; ++i) t[int64_t(i)] = v[order[first + i]];
  return t;
}
torch::Tensor pick_categories(const ViewSet& s, const std::vector<size_t>& order, size_t first, size_t n) {
  const int64_t c = int64_t(view_categories().size());
  torch::Tensor t = torch::empty({int64_t(n), c});
  for (size_t i = 0; i < n; ++i) std::copy_n(&s.categories[order[first + i] * size_t(c)], size_t(c), t[int64_t(i)].data_ptr<float>());
  return t;
}

struct Heads : torch::nn::Module {
  explicit Heads(int64_t in = 512) {  // in: the pooled feature's width (a ResNet-18/34 trunk's 512)
    room = register_module("room", torch::nn::Linear(in, int64_t(view_room_types().size())));
    categories = register_module("categories", torch::nn::Linear(in, int64_t(view_categories().size())));
    wall = register_module("wall", torch::nn::Linear(in, int64_t(view_wall_patterns().size())));
  }
  torch::nn::Linear room{nullptr}, categories{nullptr}, wall{nullptr};
};

torch::Tensor loss_of(Heads& heads, const torch::Tensor& f, const torch::Tensor& room, const torch::Tensor& wall,
                      const torch::Tensor& categories) {
  namespace F = torch::nn::functional;
  torch::Tensor loss = F::binary_cross_entropy_with_logits(heads.categories(f), categories);
  if ((room >= 0).any().item<bool>()) loss = loss + F::cross_entropy(heads.room(f), room, F::CrossEntropyFuncOptions().ignore_index(-100));
  if ((wall >= 0).any().item<bool>()) loss = loss + F::cross_entropy(heads.wall(f), wall, F::CrossEntropyFuncOptions().ignore_index(-100));
  return loss;
}

// The trunk's pooled features of every view of s, in order, in eval mode.
torch::Tensor features_of(ResNetTrunk& trunk, const BackboneOptions& pre, const ViewSet& s, int batch, torch::Device device) {
  torch::NoGradGuard no_grad;
  trunk->eval();
  std::vector<size_t> order(s.images.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::vector<torch::Tensor> out;
  for (size_t i = 0; i < order.size(); i += size_t(batch)) {
    const size_t n = std::min(size_t(batch), order.size() - i);
    out.push_back(trunk->forward(batch_of(pre, s, order, i, n, device)).cpu());
  }
  return torch::cat(out);
}

int majority(const std::vector<int64_t>& labels, int classes) {
  std::vector<size_t> count(size_t(classes), 0);
  for (int64_t l : labels)
    if (l >= 0) ++count[size_t(l)];
  return int(std::max_element(count.begin(), count.end()) - count.begin());
}

LabelScores score(Heads& heads, const torch::Tensor& features, const ViewSet& s, const ViewSet& train) {
  torch::NoGradGuard no_grad;
  LabelScores out;
  out.views = s.room.size();
  const torch::Tensor room = heads.room(features).argmax(1), wall = heads.wall(features).argmax(1);
  const torch::Tensor scores = heads.categories(features).contiguous();
  const torch::Tensor cats = scores > 0;
  const int room_major = majority(train.room, int(view_room_types().size())), wall_major = majority(train.wall, int(view_wall_patterns().size()));
  const size_t c = view_categories().size();
  std::vector<double> freq(c, 0);
  for (size_t i = 0; i < train.room.size(); ++i)
    for (size_t k = 0; k < c; ++k) freq[k] += train.categories[i * c + k];
  size_t rooms = 0, walls = 0;
  double tp = 0, fp = 0, fn = 0, mtp = 0, mfp = 0, mfn = 0;
  for (size_t i = 0; i < out.views; ++i) {
    if (s.room[i] >= 0) {
      ++rooms;
      out.room_accuracy += room[int64_t(i)].item<int64_t>() == s.room[i];
      out.room_majority += s.room[i] == room_major;
    }
    if (s.wall[i] >= 0) {
      ++walls;
      out.wall_accuracy += wall[int64_t(i)].item<int64_t>() == s.wall[i];
      out.wall_majority += s.wall[i] == wall_major;
    }
    for (size_t k = 0; k < c; ++k) {
      const bool truth = s.categories[i * c + k] > 0, said = cats[int64_t(i)][int64_t(k)].item<bool>();
      const bool often = freq[k] >= 0.5 * double(train.room.size());
      tp += truth && said, fp += !truth && said, fn += truth && !said;
      mtp += truth && often, mfp += !truth && often, mfn += truth && !often;
    }
  }
  out.room_accuracy /= double(std::max<size_t>(1, rooms));
  out.room_majority /= double(std::max<size_t>(1, rooms));
  out.wall_accuracy /= double(std::max<size_t>(1, walls));
  out.wall_majority /= double(std::max<size_t>(1, walls));
  out.category_f1 = tp > 0 ? 2 * tp / (2 * tp + fp + fn) : 0;
  // Average precision per category (views ranked by its score), over the categories present.
  size_t present = 0;
  for (size_t k = 0; k < c; ++k) {
    std::vector<std::pair<float, bool>> ranked;
    size_t positives = 0;
    for (size_t i = 0; i < out.views; ++i) {
      const bool truth = s.categories[i * c + k] > 0;
      positives += truth;
      ranked.push_back({scores[int64_t(i)][int64_t(k)].item<float>(), truth});
    }
    if (positives == 0) continue;
    std::stable_sort(ranked.begin(), ranked.end(), [](auto& a, auto& b) { return a.first > b.first; });
    double hits = 0, ap = 0;
    for (size_t r = 0; r < ranked.size(); ++r)
      if (ranked[r].second) ap += ++hits / double(r + 1);
    out.category_map += ap / double(positives);
    out.category_chance_map += double(positives) / double(out.views);
    ++present;
  }
  out.category_map /= double(std::max<size_t>(1, present));
  out.category_chance_map /= double(std::max<size_t>(1, present));
  out.category_majority_f1 = mtp > 0 ? 2 * mtp / (2 * mtp + mfp + mfn) : 0;
  return out;
}
}  // namespace

std::string describe_scores(const LabelScores& s) {
  char line[256];
  std::snprintf(line, sizeof line,
                "room type %.3f (majority %.3f), wall pattern %.3f (majority %.3f), categories F1 %.3f (majority %.3f), "
                "mAP %.3f (chance %.3f)",
                s.room_accuracy, s.room_majority, s.wall_accuracy, s.wall_majority, s.category_f1, s.category_majority_f1,
                s.category_map, s.category_chance_map);
  return line;
}

BackboneTrainReport train_backbone(const BackboneTrainOptions& o) {
  const double t0 = now_seconds();
  check_training_options(o.train_scans, o.epochs, o.batch, o.lr, o.lr_schedule);
  set_torch_threads(o.threads);
  const torch::Device device = parse_device(o.device);
  torch::manual_seed(o.seed);
  BackboneTrainReport report;
  const ViewSet train = load_views(o, o.train_scans), val = load_views(o, o.val_scans);
  report.train_views = train.images.size();
  report.val_views = val.images.size();
  if (train.images.empty()) throw InputError(o.connectivity, "", "the training scans have no included viewpoints");

  ResNetTrunk trunk(o.depth);
  if (!o.init.empty()) load_resnet(o.init, trunk);
  Heads heads;
  trunk->to(device);
  heads.to(device);
  std::vector<torch::Tensor> params;
  for (auto& p : heads.parameters()) params.push_back(p);
  if (!o.freeze_trunk)
    for (auto& p : trunk->parameters()) params.push_back(p);
  torch::optim::Adam adam(params, torch::optim::AdamOptions(o.lr));
  // A frozen trunk's features are computed once (eval mode); a trained one sees every batch.
  const torch::Tensor frozen = o.freeze_trunk ? features_of(trunk, o.preprocessing, train, o.batch, device) : torch::Tensor();
  Rng rng(hash_string("train-backbone", o.seed));
  Rng flip_rng(hash_string("train-backbone hflip", o.seed));  // its own stream: --hflip leaves the order's draws as they were
  std::vector<size_t> order(train.images.size());
  const size_t steps_per_epoch = (train.images.size() + size_t(o.batch) - 1) / size_t(o.batch);
  const double total_steps = double(steps_per_epoch) * o.epochs;
  size_t step = 0;
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    std::iota(order.begin(), order.end(), size_t(0));
    shuffle(order, rng);
    if (!o.freeze_trunk) trunk->train();
    double total = 0;
    size_t batches = 0;
    for (size_t first = 0; first < order.size(); first += size_t(o.batch)) {
      const size_t n = std::min(size_t(o.batch), order.size() - first);
      if (n < 2 && !o.freeze_trunk) break;  // batch norm needs two views
      torch::Tensor f;
      if (o.freeze_trunk) {
        f = frozen.index_select(0, pick_indices(order, first, n)).to(device);
      } else {
        torch::Tensor x = batch_of(o.preprocessing, train, order, first, n, device);
        if (o.hflip) {
          torch::Tensor mirror = torch::empty({int64_t(n)}, torch::kBool);
          for (size_t i = 0; i < n; ++i) mirror[int64_t(i)] = flip_rng.uniform() < 0.5;
          mirror = mirror.to(device).view({int64_t(n), 1, 1, 1});
          x = torch::where(mirror, x.flip({3}), x);
        }
        f = trunk->forward(x);
      }
      if (o.lr_schedule == "cosine")
        for (auto& group : adam.param_groups())
          static_cast<torch::optim::AdamOptions&>(group.options()).lr(o.lr * 0.5 * (1 + std::cos(kPi * double(step) / total_steps)));
      ++step;
      const torch::Tensor loss = loss_of(heads, f, pick_rows(train.room, order, first, n).to(device),
                                         pick_rows(train.wall, order, first, n).to(device),
                                         pick_categories(train, order, first, n).to(device));
      adam.zero_grad();
      loss.backward();
      adam.step();
      total += loss.item<double>();
      ++batches;
    }
    report.epoch_loss.push_back(total / double(std::max<size_t>(1, batches)));
    std::fprintf(stderr, "train-backbone: epoch %d/%d loss %.4f [%.0f s]\n", epoch + 1, o.epochs, report.epoch_loss.back(),
                 now_seconds() - t0);
  }
  heads.to(torch::kCPU);
  const torch::Tensor train_f = o.freeze_trunk ? frozen : features_of(trunk, o.preprocessing, train, o.batch, device);
  report.train = score(heads, train_f, train, train);
  if (!val.images.empty()) report.val = score(heads, features_of(trunk, o.preprocessing, val, o.batch, device), val, train);

  trunk->to(torch::kCPU);
  nlohmann::ordered_json meta = {{"depth", o.depth},
                                 {"room_types", view_room_types()},
                                 {"wall_patterns", view_wall_patterns()},
                                 {"categories", view_categories()},
                                 {"train_scans", o.train_scans},
                                 {"frozen_trunk", o.freeze_trunk},
                                 {"init", o.init},
                                 {"epochs", o.epochs},
                                 {"batch", o.batch},
                                 {"lr", o.lr},
                                 {"lr_schedule", o.lr_schedule},
                                 {"hflip", o.hflip},
                                 {"seed", o.seed},
                                 {"views_per_viewpoint", o.views_per_viewpoint},
                                 {"view", {o.view_w, o.view_h, o.vfov_deg}},
                                 {"preprocessing", describe_backbone(o.preprocessing)}};
  save_resnet(o.output, trunk,
              {{"head.room.weight", heads.room->weight}, {"head.room.bias", heads.room->bias},
               {"head.categories.weight", heads.categories->weight}, {"head.categories.bias", heads.categories->bias},
               {"head.wall.weight", heads.wall->weight}, {"head.wall.bias", heads.wall->bias}},
              {{"navforge.backbone", meta.dump()}});
  report.seconds = now_seconds() - t0;
  return report;
}

FeatureProbeReport probe_features(const FeatureProbeOptions& o) {
  check_training_options(o.train_scans, o.epochs, o.batch, o.lr);
  set_torch_threads(o.threads);
  torch::manual_seed(o.seed);
  const FeatureStore store(o.features);
  const FeatureStoreInfo& info = store.info();
  store.require_panoramas("the probe");
  const int dim = o.orientation_only ? kOrientationDim : info.dim;
  const std::vector<float> orientation = view_orientation_features(0, AngleLayout::kInterleaved);
  // The stored viewpoints of the scans, labelled, with their features as rows of one tensor.
  auto load = [&](const std::vector<std::string>& scans, torch::Tensor* features) {
    ViewSet s;
    std::vector<float> rows;
    for (const std::string& scan : scans) {
      const ScanLabeller labelled(o.houses, scan);
      const ViewLabeller& labeller = labelled.labeller;
      const Connectivity c = read_connectivity(connectivity_file(o.connectivity, scan), scan);
      std::vector<const Viewpoint*> vps;
      for (auto& v : c.viewpoints)
        if (v.included && store.contains(feature_key(scan, v.image_id))) vps.push_back(&v);
      std::vector<std::vector<ViewLabels>> labels(vps.size());
      parallel_for(vps.size(), o.threads, [&](size_t k) {
        labels[k] = labeller.label(vps[k]->pose, info.vfov, double(info.image_w) / info.image_h);
      });
      std::vector<float> panorama(size_t(36 * info.dim));
      for (size_t k = 0; k < vps.size(); ++k) {
        if (o.orientation_only) {
          rows.insert(rows.end(), orientation.begin(), orientation.end());
        } else {
          store.get(feature_key(scan, vps[k]->image_id), panorama.data());
          rows.insert(rows.end(), panorama.begin(), panorama.end());
        }
        for (const ViewLabels& l : labels[k]) add_labels(s, l);
      }
    }
    *features = torch::from_blob(rows.data(), {int64_t(s.room.size()), dim}, torch::kFloat32).clone();
    return s;
  };
  FeatureProbeReport report;
  report.dim = dim;
  torch::Tensor train_f, val_f;
  const ViewSet train = load(o.train_scans, &train_f), val = load(o.val_scans, &val_f);
  report.train_views = train.room.size();
  report.val_views = val.room.size();
  if (train.room.empty()) throw InputError(o.features, "", "holds no viewpoint of the training scans");
  // Standardised by the training views' mean and deviation, so one learning rate suits every store.
  const torch::Tensor mean = train_f.mean(0), sd = train_f.std(0).clamp_min(1e-6);
  train_f = (train_f - mean) / sd;
  if (val_f.size(0)) val_f = (val_f - mean) / sd;
  Heads heads(dim);
  torch::optim::Adam adam(heads.parameters(), torch::optim::AdamOptions(o.lr));
  Rng rng(hash_string("probe-features", o.seed));
  std::vector<size_t> order(train.room.size());
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    std::iota(order.begin(), order.end(), size_t(0));
    shuffle(order, rng);
    for (size_t first = 0; first < order.size(); first += size_t(o.batch)) {
      const size_t n = std::min(size_t(o.batch), order.size() - first);
      const torch::Tensor loss = loss_of(heads, train_f.index_select(0, pick_indices(order, first, n)), pick_rows(train.room, order, first, n),
                                         pick_rows(train.wall, order, first, n), pick_categories(train, order, first, n));
      adam.zero_grad();
      loss.backward();
      adam.step();
    }
  }
  report.train = score(heads, train_f, train, train);
  if (!val.room.empty()) report.val = score(heads, val_f, val, train);
  return report;
}

int label_feature_dim(bool pool_room_types) {
  const size_t rooms = view_room_types().size();
  return int(rooms + view_wall_patterns().size() + view_categories().size() + (pool_room_types ? rooms : 0));
}

namespace {
// A train-backbone file's three heads as row-major [classes, in] weights and biases, read without
// libtorch so that the predictions are the same bytes on any machine and thread count.
struct LabelHeads {
  struct Linear {
    std::vector<float> weight, bias;
  };
  Linear room, wall, categories;
  LabelHeads(const std::string& file, int in) {
    const ShardReader r(file);
    auto floats = [&](const std::string& tensor, size_t want) {
      if (!r.has(tensor)) throw InputError(file, tensor, "is missing: not a train-backbone file");
      const TensorView& t = r.tensor(tensor);
      if (t.dtype != DType::F32 || size_t(t.numel()) != want)
        throw InputError(file, tensor, "is not " + std::to_string(want) + " float32 values (the store's features are " +
                                           std::to_string(in) + "-d)");
      const auto v = t.as<float>();
      return std::vector<float>(v.begin(), v.end());
    };
    auto read = [&](const std::string& name, size_t classes) {
      return Linear{floats("head." + name + ".weight", classes * size_t(in)), floats("head." + name + ".bias", classes)};
    };
    room = read("room", view_room_types().size());
    wall = read("wall", view_wall_patterns().size());
    categories = read("categories", view_categories().size());
  }
  // One view's feature x (in floats) -> its 78 predictions, written to out.
  void predict(const float* x, int in, float* out) const {
    auto logits = [&](const Linear& l, float* y) {
      const size_t classes = l.bias.size();
      for (size_t c = 0; c < classes; ++c) {
        double acc = l.bias[c];
        const float* w = &l.weight[c * size_t(in)];
        for (int k = 0; k < in; ++k) acc += double(w[k]) * x[k];
        y[c] = float(acc);
      }
      return classes;
    };
    auto softmax = [](float* y, size_t n) {
      const float top = *std::max_element(y, y + n);
      double sum = 0;
      for (size_t i = 0; i < n; ++i) sum += y[i] = std::exp(y[i] - top);
      for (size_t i = 0; i < n; ++i) y[i] = float(y[i] / sum);
    };
    const size_t n_room = logits(room, out);
    softmax(out, n_room);
    const size_t n_wall = logits(wall, out + n_room);
    softmax(out + n_room, n_wall);
    float* cat = out + n_room + n_wall;
    const size_t n_cat = logits(categories, cat);
    for (size_t i = 0; i < n_cat; ++i) cat[i] = float(1 / (1 + std::exp(-double(cat[i]))));
  }
};

// A viewpoint's row of kNumViews views of `dim` numbers, the first label_feature_dim() of each
// filled: writes the viewpoint's room types (the mean of the views' room-type blocks, summed in
// double in view order) after every view's labels.
void append_viewpoint_room_types(float* row, int dim) {
  const int rooms = int(view_room_types().size()), labels = label_feature_dim();
  for (int r = 0; r < rooms; ++r) {
    double sum = 0;
    for (int view = 0; view < kNumViews; ++view) sum += row[size_t(view * dim + r)];
    const float mean = float(sum / kNumViews);
    for (int view = 0; view < kNumViews; ++view) row[size_t(view * dim + labels + r)] = mean;
  }
}
}  // namespace

size_t write_label_features(const LabelFeaturesOptions& o, Provenance provenance) {
  if (o.predict_with.empty() && (o.houses.empty() || o.connectivity.empty()))
    throw OptionError("houses", "the generator's labels need the houses and the connectivity (or --predict-with a backbone)");
  const FeatureStore like(o.like);
  like.require_panoramas("label-features");
  const FeatureStoreInfo& geometry = like.info();
  FeatureStoreInfo info;
  info.dim = label_feature_dim(o.pool_room_types);
  info.dtype = DType::F32;
  info.image_w = geometry.image_w, info.image_h = geometry.image_h, info.vfov = geometry.vfov;
  info.model = o.predict_with.empty() ? "labels" : "labels predicted by " + std::filesystem::path(o.predict_with).filename().string();
  std::optional<LabelHeads> heads;
  if (!o.predict_with.empty()) {
    heads.emplace(o.predict_with, geometry.dim);
    provenance.inputs.push_back(describe_input(o.predict_with));
  }
  provenance.inputs.push_back(describe_input(manifest_path(o.like)));
  // The store's keys split, and grouped by scan in store order (a store holds each scan's
  // viewpoints together).
  std::vector<std::pair<std::string, std::vector<std::string>>> scans;
  for (const std::string& key : like.keys()) {
    std::string scan, viewpoint;
    if (!split_feature_key(key, &scan, &viewpoint)) throw InputError(o.like, key, "is not a <scan>_<viewpoint> key");
    if (scans.empty() || scans.back().first != scan) scans.push_back({scan, {}});
    scans.back().second.push_back(viewpoint);
  }
  FeatureStoreWriter out(o.output, info, 128);
  if (heads) {  // the backbone's predictions from the stored features, record by record: no labeller
    std::vector<float> stored(size_t(kNumViews * geometry.dim)), row(size_t(kNumViews * info.dim));
    size_t index = 0;
    for (const auto& [scan, viewpoints] : scans)
      for (const std::string& viewpoint : viewpoints) {
        like.get(index++, stored.data());
        for (int view = 0; view < kNumViews; ++view)
          heads->predict(&stored[size_t(view * geometry.dim)], geometry.dim, &row[size_t(view * info.dim)]);
        if (o.pool_room_types) append_viewpoint_room_types(row.data(), info.dim);
        out.add(scan, viewpoint, row.data());
      }
  } else {
    const int n_room = int(view_room_types().size()), n_wall = int(view_wall_patterns().size());
    for (const auto& [scan, viewpoints] : scans) {
      const ScanLabeller labelled(o.houses, scan);
      const std::string file = connectivity_file(o.connectivity, scan);
      const Connectivity c = read_connectivity(file, scan);
      std::vector<std::vector<float>> rows(viewpoints.size());
      parallel_for(viewpoints.size(), o.threads, [&](size_t k) {
        const auto v = std::find_if(c.viewpoints.begin(), c.viewpoints.end(),
                                    [&](const Viewpoint& w) { return w.image_id == viewpoints[k]; });
        if (v == c.viewpoints.end()) throw InputError(file, viewpoints[k], "the store's viewpoint is not in the graph");
        std::vector<float>& row = rows[k];
        row.assign(size_t(kNumViews * info.dim), 0.f);
        const std::vector<ViewLabels> labels = labelled.labeller.label(v->pose, info.vfov, double(info.image_w) / info.image_h);
        for (int view = 0; view < kNumViews; ++view) {
          float* f = &row[size_t(view * info.dim)];
          const ViewLabels& l = labels[size_t(view)];
          if (l.room_type >= 0) f[l.room_type] = 1;
          if (l.wall_pattern >= 0) f[n_room + l.wall_pattern] = 1;
          for (size_t j = 0; j < l.categories.size(); ++j) f[n_room + n_wall + int(j)] = float(l.categories[j]);
        }
        if (o.pool_room_types) append_viewpoint_room_types(row.data(), info.dim);
      });
      for (size_t k = 0; k < viewpoints.size(); ++k) out.add(scan, viewpoints[k], rows[k].data());
    }
  }
  const size_t written = size_t(out.records());
  out.finish(std::move(provenance));
  return written;
}

}  // namespace navforge
