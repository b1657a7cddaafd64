#!/usr/bin/python3
"""featurize benchmarks: navforge beside torch on the same CPU, same threads, same script.

  bench_featurize.py --bin build/bin [--threads 2] [--quick]

1. skybox -> 36 views (panoramas/s), 1024^2 faces -> 640x480 views: navforge's cv::remap renderer
   vs the same projection written in vectorised torch (ray rotation, face choice, bilinear gather);
   and with JPEG decoding of the six faces (OpenCV vs PIL).
2. CNN features (views/s) at 224x224 for ResNet-18 and ResNet-152: navforge's two runtimes (libtorch
   on the safetensors state dict, in float32 and, where the CPU has AVX512-BF16, --precision bf16;
   OpenCV DNN on an ONNX export) vs torchvision's own model in
   torch, as torchvision gives it (NCHW) and converted to channels-last (the faster peer on the CPU);
   and each one's FLOP rate (the convolutions' and linear layers' multiply-adds, counted
   on the torch model) beside torch's 1024^2 GEMM rate measured in the same run, the limit every
   runtime works against.
3. featurize end to end (JPEG skyboxes -> 36 views -> features on disk, panoramas/s) on a painted
   grid world of 1024^2 faces, for ResNet-18 and ResNet-152: the featurize command, timed whole
   (start-up and model loading included), vs the same work in Python in the same run: PIL decoding
   of the six faces, the torch renderer above, torch's anti-aliased resize to 224x224, the
   torchvision trunk in batches of 12, float16 features saved with numpy. (That the features are
   torchvision's to 1e-6 relative is tests/test_featurize.cpp's check, on navforge's own views.)
"""
import argparse
import glob
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
import torch
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "reference"))
import export_resnet  # noqa: E402


def rate(line, unit):
    m = re.search(r"([0-9.]+) " + unit, line)
    if not m:
        raise SystemExit("unexpected output: " + line)
    return float(m.group(1))


def run(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip()
    return out


# ---- the torch peer of the renderer (docs/featurize.md's mapping) ----
def eye_to_cube(pose, heading, elevation):
    a, b = -math.pi / 2 + elevation, math.pi + heading
    rx = torch.tensor([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]], dtype=torch.float64)
    rz = torch.tensor([[math.cos(b), -math.sin(b), 0], [math.sin(b), math.cos(b), 0], [0, 0, 1]], dtype=torch.float64)
    r = torch.tensor(pose, dtype=torch.float64).view(4, 4)[:3, :3]
    return (rx @ rz @ r).T.float()


def torch_render(faces, pose, width, height, vfov=60.0):
    """faces: uint8 [6, n, n, 3] -> 36 views uint8 [36, h, w, 3]."""
    n = faces.shape[1]
    tv = math.tan(math.radians(vfov) / 2)
    th = tv * width / height
    c = (2 * (torch.arange(width) + 0.5) / width - 1) * th
    r = (2 * (torch.arange(height) + 0.5) / height - 1) * tv
    d = torch.stack([c.expand(height, width), r[:, None].expand(height, width), -torch.ones(height, width)], -1)
    flat = faces.float().reshape(-1, 3)
    out = []
    for ix in range(36):
        m = eye_to_cube(pose, (ix % 12) * math.pi / 6, (ix // 12 - 1) * math.pi / 6)
        v = d @ m.T
        x, y, z = v[..., 0], v[..., 1], v[..., 2]
        ax, ay, az = x.abs(), y.abs(), z.abs()
        xm = (ax >= ay) & (ax >= az)
        ym = ~xm & (ay >= az)
        zm = ~xm & ~ym
        face = torch.where(xm, torch.where(x > 0, 2, 4), torch.where(ym, torch.where(y > 0, 0, 5), torch.where(z > 0, 1, 3)))
        ma = torch.where(xm, ax, torch.where(ym, ay, az))
        sc = torch.where(xm, torch.where(x > 0, -z, z), torch.where(ym, x, torch.where(z > 0, x, -x)))
        tc = torch.where(xm | zm, -y, torch.where(y > 0, z, -z))
        px = ((sc / ma + 1) * 0.5 * n - 0.5).clamp(0, n - 1)
        py = ((tc / ma + 1) * 0.5 * n - 0.5).clamp(0, n - 1)
        x0, y0 = px.floor().long().clamp(max=n - 2), py.floor().long().clamp(max=n - 2)
        fx, fy = (px - x0)[..., None], (py - y0)[..., None]
        base = face * n * n

        def at(yy, xx):
            return flat[base + yy * n + xx]

        top = at(y0, x0) * (1 - fx) + at(y0, x0 + 1) * fx
        bot = at(y0 + 1, x0) * (1 - fx) + at(y0 + 1, x0 + 1) * fx
        out.append((top * (1 - fy) + bot * fy).round().clamp(0, 255).to(torch.uint8))
    return torch.stack(out)


def bench_render(args, tmp):
    jpeg_dir = os.path.join(tmp, "faces")
    nav = run([args.bin + "/bench-featurize", "render", "--face", "1024", "--panos", str(args.panos), "--threads",
               str(args.threads)])
    nav_jpeg = run([args.bin + "/bench-featurize", "render", "--face", "1024", "--panos", str(args.panos), "--threads",
                    str(args.threads), "--jpeg", jpeg_dir])
    faces = torch.from_numpy(np.stack([np.asarray(Image.open(os.path.join(jpeg_dir, "p_skybox%d_sami.jpg" % i)))
                                       for i in range(6)]))
    c, s = math.cos(0.3), math.sin(0.3)
    pose = [c, 0, -s, 0, s, 0, c, 0, 0, -1, 0, 1.5, 0, 0, 0, 1]
    torch_render(faces, pose, 640, 480)  # warm-up
    t0 = time.perf_counter()
    for _ in range(args.panos):
        torch_render(faces, pose, 640, 480)
    peer = args.panos / (time.perf_counter() - t0)
    t0 = time.perf_counter()
    for _ in range(args.panos):
        f = torch.from_numpy(np.stack([np.asarray(Image.open(os.path.join(jpeg_dir, "p_skybox%d_sami.jpg" % i)))
                                       for i in range(6)]))
        torch_render(f, pose, 640, 480)
    peer_jpeg = args.panos / (time.perf_counter() - t0)
    a, b = rate(nav, "panoramas/s"), rate(nav_jpeg, "panoramas/s")
    print("skybox -> 36 views of 640x480 from 1024^2 faces, %d threads:" % args.threads)
    print("  navforge (cv::remap)       %8.2f panoramas/s   torch peer %8.2f   ratio %.1fx" % (a, peer, a / peer))
    print("  with JPEG decode of faces  %8.2f panoramas/s   PIL+torch  %8.2f   ratio %.1fx" % (b, peer_jpeg, b / peer_jpeg))
    print("  " + nav.splitlines()[-1])  # one panorama's phases on one thread, and the remap's bound
    print("  " + re.search(r"checksum \w+", nav).group(0) + " (a hash of every pixel of the first panorama's views)")


BF16 = "avx512_bf16" in open("/proc/cpuinfo").read()


def export_weights(tmp, arch):
    """The random (seed 0) torchvision network as tmp/<arch>.safetensors and .onnx, written once."""
    onnx, weights = os.path.join(tmp, arch + ".onnx"), os.path.join(tmp, arch + ".safetensors")
    if not os.path.exists(weights):
        subprocess.run(["/usr/bin/python3", os.path.join(HERE, "..", "tests", "reference", "export_resnet.py"), "--arch",
                        arch, "--onnx", onnx, "--safetensors", weights], check=True, capture_output=True)
    return onnx, weights


def bench_cnn(args, tmp, arch, views, batch):
    onnx, weights = export_weights(tmp, arch)
    model = export_resnet.make_model(arch, 0)[0]  # the trunk: what featurize runs
    x = torch.rand(views, 3, 224, 224)
    runtimes = [("libtorch", weights, 6, "float32"), ("OpenCV DNN", onnx, batch, "float32")]
    if BF16:  # --precision bf16 where the CPU multiplies bfloat16
        runtimes.insert(1, ("libtorch bf16", weights, 6, "bf16"))
    best = {name: 0.0 for name, _, _, _ in runtimes}
    best["torchvision"] = best["torchvision CL"] = 0.0  # as torchvision gives it (NCHW), and channels-last
    model_cl = export_resnet.make_model(arch, 0)[0].to(memory_format=torch.channels_last)
    x_cl = x.contiguous(memory_format=torch.channels_last)
    # Interleaved rounds, best of each: this machine is shared and its speed drifts.
    for _ in range(args.rounds):
        # libtorch at featurize's default batch (6: one pass per thread, 36 = 6 x 6 views balances 2 and 3 threads).
        for name, path, b, precision in runtimes:
            best[name] = max(best[name], rate(run([args.bin + "/bench-featurize", "cnn", "--model", path, "--input", "224",
                                                   "--views", str(views), "--batch", str(b), "--threads",
                                                   str(args.threads), "--precision", precision]), "views/s"))
        for name, m, xs in (("torchvision", model, x), ("torchvision CL", model_cl, x_cl)):
            with torch.no_grad():
                m(xs[:batch])  # warm-up
                t0 = time.perf_counter()
                for i in range(0, views, batch):
                    m(xs[i:i + batch])
                best[name] = max(best[name], views / (time.perf_counter() - t0))
    # The limit: each runtime's FLOP rate on this network beside the GEMM rate, in the same run.
    gflop = conv_gflop(model)
    gemm = gemm_gflops()
    peer = best["torchvision"]
    print("  %-10s torchvision %7.2f views/s (%d views, batch %d); %.2f GFLOP a view; GEMM %.1f GFLOP/s"
          % (arch, peer, views, batch, gflop, gemm))
    for name in best:
        v = best[name]
        print("  %-10s %-14s %7.2f views/s   ratio to torchvision %.2fx (channels-last %.2fx)   %.1f GFLOP/s = %.2f of GEMM"
              % ("", name, v, v / peer, v / best["torchvision CL"], gflop * v, gflop * v / gemm))


def peer_featurize(world, scan, model, out):
    """The torchvision pipeline: every included viewpoint's faces -> 36 views -> trunk features."""
    mean = torch.tensor(export_resnet.MEAN).view(1, 3, 1, 1)
    std = torch.tensor(export_resnet.STD).view(1, 3, 1, 1)
    feats = {}
    for v in json.load(open(os.path.join(world, scan + "_connectivity.json"))):
        if not v["included"]:
            continue
        sky = os.path.join(world, "images", scan, "matterport_skybox_images", v["image_id"] + "_skybox%d_sami.jpg")
        faces = torch.from_numpy(np.stack([np.asarray(Image.open(sky % i).convert("RGB")) for i in range(6)]))
        x = torch_render(faces, v["pose"], 640, 480).permute(0, 3, 1, 2).float() / 255
        x = (torch.nn.functional.interpolate(x, size=(224, 224), mode="bilinear", antialias=True) - mean) / std
        with torch.no_grad():
            feats[scan + "_" + v["image_id"]] = torch.cat([model(x[i:i + 12]) for i in range(0, 36, 12)]).half().numpy()
    np.savez(out, **feats)
    return len(feats)


def bench_end_to_end(args, tmp, arch):
    world = os.path.join(tmp, "world")
    if not os.path.isdir(world):
        run([args.bin + "/make-grid-world", "--houses", "1", "--min-side", str(args.grid), "--max-side", str(args.grid),
             "--skyboxes", "1024", "--skybox-layout", "faces", "--seed", "3", "--threads", str(args.threads), "-o", world])
    scan = os.path.basename(glob.glob(os.path.join(world, "*_connectivity.json"))[0]).split("_")[0]
    weights = export_weights(tmp, arch)[1]
    model = export_resnet.make_model(arch, 0)[0]
    best_nav, best_peer, panos = 0.0, 0.0, 0
    for r in range(args.rounds):  # interleaved, the best of each
        store = os.path.join(tmp, "store-%s-%d" % (arch, r))
        t0 = time.perf_counter()
        run([args.bin + "/featurize", "--connectivity", world, "--images", os.path.join(world, "images"), "--scans", scan,
             "--model", weights, "--threads", str(args.threads), "-o", store])
        nav_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        panos = peer_featurize(world, scan, model, os.path.join(tmp, "peer-%s-%d.npz" % (arch, r)))
        peer_s = time.perf_counter() - t0
        best_nav, best_peer = max(best_nav, panos / nav_s), max(best_peer, panos / peer_s)
    print("  %-10s featurize %6.3f panoramas/s   torchvision pipeline %6.3f   ratio %.2fx   (%d panoramas, %d threads)"
          % (arch, best_nav, best_peer, best_nav / best_peer, panos, args.threads))


def conv_gflop(model):
    """GFLOP (2 per multiply-add) of one 224x224 view through the convolutions and linear layers."""
    total = [0]

    def hook(m, inp, out):
        if isinstance(m, torch.nn.Conv2d):
            total[0] += 2 * out.numel() * (m.in_channels // m.groups) * m.kernel_size[0] * m.kernel_size[1]
        elif isinstance(m, torch.nn.Linear):
            total[0] += 2 * out.numel() * m.in_features
    handles = [m.register_forward_hook(hook) for m in model.modules() if isinstance(m, (torch.nn.Conv2d, torch.nn.Linear))]
    with torch.no_grad():
        model(torch.zeros(1, 3, 224, 224))
    for h in handles:
        h.remove()
    return total[0] / 1e9


def gemm_gflops():
    """torch's 1024^2 float32 GEMM rate on these threads, best of 5."""
    a, b = torch.rand(1024, 1024), torch.rand(1024, 1024)
    a @ b
    best = 0.0
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(4):
            a @ b
        best = max(best, 4 * 2 * 1024 ** 3 / (time.perf_counter() - t0) / 1e9)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--panos", type=int, default=4)
    ap.add_argument("--rounds", type=int, default=2, help="interleaved CNN rounds; the best of each is kept")
    ap.add_argument("--grid", type=int, default=2, help="end to end: a grid house of N x N panoramas")
    ap.add_argument("--sections", default="render,cnn,end-to-end", help="which of the three to run")
    ap.add_argument("--quick", action="store_true", help="fewer views (a smoke run)")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    with tempfile.TemporaryDirectory() as tmp:
        sections = args.sections.split(",")
        if "render" in sections:
            bench_render(args, tmp)
        if "cnn" in sections:
            print("CNN features at 224x224, %d threads:" % args.threads)
            bench_cnn(args, tmp, "resnet18", 12 if args.quick else 72, 12)
            bench_cnn(args, tmp, "resnet152", 4 if args.quick else 24, 4 if args.quick else 12)
        if "end-to-end" in sections:
            print("featurize end to end (JPEG skyboxes -> 36 views of 640x480 -> 224x224 features on disk):")
            for arch in ("resnet18", "resnet152"):
                bench_end_to_end(args, tmp, arch)
        print("(the store's random-lookup rate and read bandwidth: bench-feature-store)")


if __name__ == "__main__":
    main()
