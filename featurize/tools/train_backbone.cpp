// train-backbone: a ResNet trained on the synthetic world's own views and labels
// (navforge/featurize/train_backbone.h, docs/featurize.md); featurize --model runs the result.
//   train-backbone --connectivity G --images I --houses H --scans-file train.txt --val-scans-file unseen.txt
//                  --width 128 --height 96 --input-size 64x48 -o backbone.safetensors
// --freeze-trunk [--init M]: a linear probe of a trunk (the heads alone trained on its features).
#include <cstdio>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/featurize/train_backbone.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Train a ResNet on the synthetic world's views (room type, object categories, wall pattern).", "train-backbone"};
  BackboneTrainOptions o;
  std::string scans_file, val_scans_file, preset = "torchvision", input_size, arch = "resnet18";
  add_connectivity_option(app, &o.connectivity);
  app.add_option("--images", o.images, "render-skyboxes' output folder")->required();
  app.add_option("--houses", o.houses, "make-houses' output folder (the labels and meshes)")->required();
  app.add_option("--scans-file", scans_file, "the training houses, one scan a line")->required();
  app.add_option("--val-scans-file", val_scans_file, "held-out houses: scored, never selected on");
  app.add_option("--width", o.view_w, "view width, as featurize renders it")->capture_default_str();
  app.add_option("--height", o.view_h, "view height")->capture_default_str();
  app.add_option("--preset", preset, "preprocessing: torchvision (as featurize's --preset)")->capture_default_str();
  app.add_option("--input-size", input_size, "WxH the views are resized to (featurize's --input-size)");
  app.add_option("--arch", arch, "resnet18 or resnet34")->capture_default_str();
  app.add_option("--init", o.init, "a torchvision ResNet state dict (.safetensors) to start from; default random");
  app.add_flag("--freeze-trunk", o.freeze_trunk, "train the heads only: a linear probe of the trunk");
  app.add_option("--views", o.views_per_viewpoint, "views a viewpoint, of its 36 (a seeded choice)")->capture_default_str();
  app.add_option("--epochs", o.epochs, "passes over the training views")->capture_default_str();
  app.add_option("--batch", o.batch, "views a step")->capture_default_str();
  app.add_option("--lr", o.lr, "Adam's learning rate")->capture_default_str();
  app.add_option("--lr-schedule", o.lr_schedule, "constant, or cosine (decayed to 0 over the run's steps)")->capture_default_str();
  app.add_flag("--hflip", o.hflip, "mirror a seeded half of each batch's views left-right (augmentation)");
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  add_threads_option(app, &o.threads);
  add_device_option(app, &o.device);
  app.add_option("-o,--output", o.output, "the trained trunk and heads (.safetensors)")->required();
  return tool_main(app, argc, argv, [&] {
    if (!apply_backbone_preset(preset, &o.preprocessing)) throw InputError("", "--preset", "'" + preset + "' is unknown");
    if (!input_size.empty()) {
      int w = 0, h = 0;
      if (std::sscanf(input_size.c_str(), "%dx%d", &w, &h) != 2 || w < 8 || h < 8)
        throw InputError("", "--input-size", "'" + input_size + "' is not WxH (at least 8x8)");
      o.preprocessing.input_w = w, o.preprocessing.input_h = h;
      o.preprocessing.crop_w = o.preprocessing.crop_h = 0;
    }
    if (arch != "resnet18" && arch != "resnet34") throw InputError("", "--arch", "'" + arch + "' is not resnet18 or resnet34");
    o.depth = arch == "resnet18" ? 18 : 34;
    o.train_scans = read_scan_list(scans_file);
    if (!val_scans_file.empty()) o.val_scans = read_scan_list(val_scans_file);
    const BackboneTrainReport r = train_backbone(o);
    auto line = [](const char* split, const LabelScores& s) {
      std::fprintf(stderr, "train-backbone: %s %zu views: %s\n", split, s.views, describe_scores(s).c_str());
    };
    line("train", r.train);
    if (r.val_views) line("held-out", r.val);
    std::fprintf(stderr, "train-backbone: %zu training views, %d epochs in %.1f s -> %s\n", r.train_views, o.epochs, r.seconds,
                 o.output.c_str());
  }, {{"train_scans", "--scans-file"}});
}
