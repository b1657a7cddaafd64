"""The navforge feature store (schema navforge.features): scan_vp -> [views, dim], read lazily."""
import os

import numpy as np

from .safetensors import open_safetensors, read_manifest, string_table


class FeatureStore:
    def __init__(self, folder):
        self.folder = folder
        self.manifest = read_manifest(folder, "navforge.features")
        extra = self.manifest["extra"]
        self.views, self.dim = int(extra["views"]), int(extra["dim"])
        self._features, self.keys, starts = [], [], [0]
        for s in self.manifest["shards"]:
            _, t = open_safetensors(os.path.join(folder, s["file"]))
            self._features.append(t["features"])
            self.keys += string_table(t["keys"])
            starts.append(starts[-1] + s["records"])
        self._starts = np.array(starts, dtype=np.int64)
        self.index = {k: i for i, k in enumerate(self.keys)}

    def __len__(self):
        return len(self.keys)

    def get(self, i):
        """Record i (its position in keys) as float32 [views, dim]."""
        s = int(np.searchsorted(self._starts, i, side="right")) - 1
        return np.asarray(self._features[s][i - self._starts[s]], dtype=np.float32)

    def __getitem__(self, key):
        return self.get(self.index[key])
