#!/usr/bin/python3
"""A randomly initialised torchvision ResNet, exported to ONNX, and its features on images.

No weights can be downloaded here, so tests (and the demo) use random networks. Two Debian
facts shape the export (docs/featurize.md): OpenCV 4.6 reads torch 1.13's opset-13 ResNets cut at
the global pool plus a Flatten, but rejects the Identity nodes the exporter writes when
parameters are identical, as freshly initialised BatchNorms are: so every BatchNorm gets random
weights, biases and running statistics before export.

  export_resnet.py --arch resnet18 --seed 0 [--onnx model.onnx] [--safetensors model.safetensors]
                   [--images a.png b.png --features f.bin]
                   [--with-logits [--logits l.bin]]

--features writes float32 [n, D] (little-endian, raw) computed by torch with the torchvision
preprocessing on images already at the network's input size: RGB, /255, ImageNet mean and std.
That is the independent reference navforge's OpenCV path is compared with. --with-logits exports
the whole classifier with two outputs, "features" (the pooled trunk) and "logits" (its fc layer),
the layout featurize --logits reads with the torchvision preset; --logits writes torch's float32
[n, 1000] logits.
"""
import argparse
import os
import sys

import numpy as np
import torch
import torchvision
from PIL import Image

MEAN = [0.485, 0.456, 0.406]
STD = [0.229, 0.224, 0.225]


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from resnet_to_safetensors import random_resnet, write_safetensors  # noqa: E402


def make_model(arch, seed):
    """The random network (random batch norms too) as its pooled trunk and its classifier, and
    the whole network (whose state dict --safetensors writes)."""
    net = random_resnet(arch, seed)
    # Up to the global average pool, then Flatten: [N, 3, H, W] -> [N, D].
    trunk = torch.nn.Sequential(*list(net.children())[:-1], torch.nn.Flatten(1))
    return trunk.eval(), net.fc.eval(), net


class WithLogits(torch.nn.Module):
    """The pooled feature and the classifier's output, as two graph outputs."""

    def __init__(self, trunk, fc):
        super().__init__()
        self.trunk, self.fc = trunk, fc

    def forward(self, x):
        f = self.trunk(x)
        return f, self.fc(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--arch", default="resnet18")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--onnx", help="the network as ONNX (OpenCV DNN's input)")
    ap.add_argument("--safetensors", help="its state dict as safetensors (featurize's libtorch input)")
    ap.add_argument("--size", type=int, default=224, help="export input size (any size works at run time)")
    ap.add_argument("--images", nargs="*", default=[])
    ap.add_argument("--features")
    ap.add_argument("--with-logits", action="store_true")
    ap.add_argument("--logits")
    ap.add_argument("--center-crop", type=int, nargs=2, metavar=("H", "W"),
                    help="torchvision's center_crop of each image before normalising")
    args = ap.parse_args()
    torch.set_num_threads(1)
    trunk, fc, net = make_model(args.arch, args.seed)
    if args.safetensors:
        write_safetensors(net.state_dict(), args.safetensors)
    if args.onnx:
        model = WithLogits(trunk, fc).eval() if args.with_logits else trunk
        outputs = ["features", "logits"] if args.with_logits else ["features"]
        dummy = torch.zeros(1, 3, args.size, args.size)
        tmp = args.onnx + ".tmp-%d" % os.getpid()
        axes = {"input": {0: "batch", 2: "height", 3: "width"}}
        axes.update({name: {0: "batch"} for name in outputs})
        torch.onnx.export(model, dummy, tmp, opset_version=13, input_names=["input"], output_names=outputs,
                          dynamic_axes=axes)
        os.replace(tmp, args.onnx)
    if args.features:
        mean = torch.tensor(MEAN).view(1, 3, 1, 1)
        std = torch.tensor(STD).view(1, 3, 1, 1)
        batch = []
        for path in args.images:
            rgb = np.asarray(Image.open(path).convert("RGB"), dtype=np.float32) / 255.0
            t = torch.from_numpy(rgb).permute(2, 0, 1)
            if args.center_crop:
                t = torchvision.transforms.functional.center_crop(t, args.center_crop)
            batch.append(t)
        x = (torch.stack(batch) - mean) / std
        with torch.no_grad():
            f = trunk(x)
            if args.logits:
                fc(f).numpy().astype("<f4").tofile(args.logits)
            f = f.numpy().astype("<f4")
        f.tofile(args.features)
        print("features", f.shape, file=sys.stderr)


if __name__ == "__main__":
    main()
