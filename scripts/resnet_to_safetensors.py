#!/usr/bin/python3
"""A torchvision ResNet's state dict as a safetensors file, the weights `featurize --model
X.safetensors` runs on libtorch (docs/featurize.md). Run it where torch and torchvision are
installed; the file keeps torchvision's parameter names (conv1.weight, bn1.running_var,
layer1.0.conv1.weight, ..., fc.weight) as float32.

  resnet_to_safetensors.py --arch resnet152 --weights IMAGENET1K_V1 -o resnet152.safetensors
  resnet_to_safetensors.py --arch resnet50 --checkpoint my_model.pth -o my_resnet50.safetensors
  resnet_to_safetensors.py --arch resnet18 --random-seed 0 -o random_resnet18.safetensors

--weights downloads torchvision's published weights (needs the network); --checkpoint reads a
saved state dict (a bare one, or under "state_dict" / "model", with DataParallel's "module."
prefixes dropped) into the architecture, so every tensor is checked; --random-seed initialises
one randomly, batch norms included (what navforge's tests and demo use: no weights can be
downloaded on its build machines).
"""
import argparse
import json
import os
import struct
import sys

import torch
import torchvision


def random_resnet(arch, seed):
    """A randomly initialised torchvision model whose batch norms are not the identity (random
    weights, biases and running statistics), so that folding them is tested."""
    torch.manual_seed(seed)
    net = getattr(torchvision.models, arch)(weights=None)
    with torch.no_grad():
        for m in net.modules():
            if isinstance(m, torch.nn.BatchNorm2d):
                m.weight.uniform_(0.5, 1.5)
                m.bias.normal_(0.0, 0.1)
                m.running_mean.normal_(0.0, 0.1)
                m.running_var.uniform_(0.5, 1.5)
    return net.eval()


def write_safetensors(state_dict, path, metadata=None):
    """The floating-point tensors of a state dict as float32 safetensors (the format: an 8-byte
    little-endian header length, the JSON header, then the tensors' bytes in header order),
    written to a temporary name and renamed."""
    tensors = [(k, v.detach().to(torch.float32).contiguous().cpu()) for k, v in state_dict.items()
               if v.is_floating_point()]
    header, offset = {}, 0
    for name, t in tensors:
        n = t.numel() * 4
        header[name] = {"dtype": "F32", "shape": list(t.shape), "data_offsets": [offset, offset + n]}
        offset += n
    if metadata:
        header["__metadata__"] = metadata
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for _, t in tensors:
            f.write(t.numpy().astype("<f4").tobytes())
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--arch", required=True, help="a torchvision.models ResNet: resnet18, resnet34, resnet50, "
                    "resnet101, resnet152 (or resnext50_32x4d, wide_resnet50_2, ...)")
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--weights", help="torchvision's weights enum name, e.g. IMAGENET1K_V1 (downloads)")
    src.add_argument("--checkpoint", help="a saved state dict (.pth)")
    src.add_argument("--random-seed", type=int, help="random weights from this seed")
    ap.add_argument("-o", "--output", required=True)
    args = ap.parse_args()
    if args.random_seed is not None:
        net, origin = random_resnet(args.arch, args.random_seed), f"random seed {args.random_seed}"
    elif args.weights:
        net, origin = getattr(torchvision.models, args.arch)(weights=args.weights), f"torchvision {args.weights}"
    else:
        state = torch.load(args.checkpoint, map_location="cpu")
        for key in ("state_dict", "model"):
            if isinstance(state, dict) and key in state and isinstance(state[key], dict):
                state = state[key]
        state = {k[len("module."):] if k.startswith("module.") else k: v for k, v in state.items()}
        net = getattr(torchvision.models, args.arch)(weights=None)
        net.load_state_dict(state)  # strict: a wrong architecture or a missing tensor is an error here
        origin = os.path.basename(args.checkpoint)
    write_safetensors(net.state_dict(), args.output, {"arch": args.arch, "origin": origin})
    print(f"{args.output}: {args.arch} ({origin})", file=sys.stderr)


if __name__ == "__main__":
    main()
