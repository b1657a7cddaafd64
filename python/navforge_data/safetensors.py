"""safetensors files mapped with numpy (no copy), and navforge dataset manifests."""
import json
import os
import struct

import numpy as np

_DTYPES = {"BOOL": "?", "U8": "u1", "I8": "i1", "I16": "<i2", "U16": "<u2", "F16": "<f2", "I32": "<i4",
           "U32": "<u4", "F32": "<f4", "I64": "<i8", "U64": "<u8", "F64": "<f8"}


class SafetensorsError(ValueError):
    pass


def open_safetensors(path):
    """Returns (metadata dict, {name: read-only numpy array mapped from the file})."""
    size = os.path.getsize(path)
    with open(path, "rb") as f:
        head = f.read(8)
        if len(head) < 8:
            raise SafetensorsError(f"{path}: shorter than a safetensors header")
        n = struct.unpack("<Q", head)[0]
        if 8 + n > size:
            raise SafetensorsError(f"{path}: header length {n} runs past the end of the file")
        header = json.loads(f.read(n))
    metadata = header.pop("__metadata__", {}) or {}
    tensors = {}
    for name, t in header.items():
        if t["dtype"] not in _DTYPES:
            raise SafetensorsError(f"{path}: tensor {name}: unknown dtype {t['dtype']}")
        dtype = np.dtype(_DTYPES[t["dtype"]])
        shape = tuple(t["shape"])
        b, e = t["data_offsets"]
        count = int(np.prod(shape, dtype=np.int64))
        if e - b != count * dtype.itemsize or 8 + n + e > size:
            raise SafetensorsError(f"{path}: tensor {name}: byte range does not match its shape")
        if count == 0:
            tensors[name] = np.empty(shape, dtype)
        else:
            tensors[name] = np.memmap(path, dtype=dtype, mode="r", offset=8 + n + b, shape=shape)
    return metadata, tensors


def read_manifest(folder, schema=None):
    """manifest.json of a dataset folder, with every shard's size checked."""
    path = os.path.join(folder, "manifest.json")
    with open(path) as f:
        m = json.load(f)
    if schema is not None and m.get("schema") != schema:
        raise SafetensorsError(f"{path}: schema {m.get('schema')!r} is not {schema!r}")
    for s in m["shards"]:
        p = os.path.join(folder, s["file"])
        if os.path.getsize(p) != s["bytes"]:
            raise SafetensorsError(f"{p}: size differs from the manifest's {s['bytes']} bytes")
    return m


def string_table(array):
    """A zero-padded U8 [n, width] table as a list of str."""
    return [bytes(row).rstrip(b"\0").decode("ascii") for row in np.asarray(array)]
