#!/usr/bin/env bash
# The one place packages arrive from. Idempotent: installs only what is missing.
# Debian 12 packages only (the README's "Build by hand" lists what they are for). Run as root, or with sudo available.
#   scripts/setup.sh          what `make demo`, `make test` and `make fuzz` need
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # linear algebra, images/CNN, meshes (no SuiteSparse/GraphBLAS: slower than per-source Dijkstra
  # on navigation graphs, measured in docs/mesh.md, "Shortest paths")
  libeigen3-dev libopencv-dev libassimp-dev
  # trained models; without OpenBLAS Debian's libtorch uses a ~30x slower reference BLAS
  libtorch-dev libopenblas0-pthread
  # JSON, CLI, compression, interchange, scale-out, ray casting
  nlohmann-json3-dev libsimdjson-dev libcli11-dev libzstd-dev libhdf5-dev
  libopenmpi-dev openmpi-bin libembree-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # Python: the reader package and reference peers in benchmarks
  python3-numpy python3-networkx python3-torch python3-torchvision python3-pil
  # HDF5 peers of the HAMT/DUET round-trip tests
  python3-h5py hdf5-tools
  # the independent BLEU of the speaker metric tests
  python3-nltk
  # the report test opens the HTML page in a headless browser
  chromium
  # navforge_sim, the MatterSim-compatible Python module
  pybind11-dev python3-dev
  # installing (docs/install.md): pip into a virtual environment with Debian's setuptools, the .deb
  # (dpkg-shlibdeps), and the install test's record of the files the installed tools open
  python3-venv python3-pip python3-setuptools python3-wheel dpkg-dev strace
  # the fuzz targets (tests/fuzz): clang with libFuzzer, ASan and UBSan; `make test` fuzzes briefly
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "setup: installing ${#missing[@]} missing package(s): ${missing[*]}" >&2
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
