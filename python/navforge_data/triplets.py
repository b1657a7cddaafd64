"""Triplet sets (schema navforge.triplets) and their instruction tables."""
import os

import numpy as np

from .safetensors import open_safetensors, read_manifest, string_table


class InstructionTable:
    def __init__(self, path):
        meta, t = open_safetensors(path)
        if meta.get("table") != "instructions":
            raise ValueError(f"{path}: not an instruction table")
        self.path_id, self.number = t["path_id"], t["number"]
        self.scan_index, self.heading, self.distance = t["scan_index"], t["heading"], t["distance"]
        self.first_triplet, self.num_steps = t["first_triplet"], t["num_steps"]
        self._text, self._offsets = t["text"], t["text_offsets"]
        self.scans, self.keys = string_table(t["scans"]), string_table(t["keys"])

    def __len__(self):
        return len(self.path_id)

    def instr_id(self, i):
        return f"{int(self.path_id[i])}_{int(self.number[i])}"

    def scan(self, i):
        return self.scans[int(self.scan_index[i])]

    def text(self, i):
        return bytes(self._text[self._offsets[i]:self._offsets[i + 1]]).decode("utf-8")

    def viewpoint(self, feature_index):
        return self.keys[int(feature_index)].split("_", 1)[1]


class ColumnShards:
    """Dataset shards whose rows are triplets: global row i -> (shard, row), columns as arrays.

    The per-triplet columns are the shards' own tensors (the writer's table,
    NAVFORGE_TRIPLET_COLUMNS, less the tensors a subclass adds: OWN_TENSORS), so a new column
    needs no edit here."""
    OWN_TENSORS = ()

    def __init__(self, folder, schema):
        self.folder = folder
        self.manifest = read_manifest(folder, schema)
        self.instructions = InstructionTable(os.path.join(folder, "instructions.safetensors"))
        self.max_candidates = int(self.manifest["extra"]["max_candidates"])
        self.shards, starts = [], [0]
        for s in self.manifest["shards"]:
            self.shards.append(open_safetensors(os.path.join(folder, s["file"]))[1])
            starts.append(starts[-1] + s["records"])
        self.starts = np.array(starts, dtype=np.int64)
        self.columns = [n for n in self.shards[0] if n not in self.OWN_TENSORS] if self.shards else []
        for s, t in zip(self.manifest["shards"], self.shards):
            if sorted(t) != sorted(self.shards[0]):
                raise ValueError(f"{os.path.join(folder, s['file'])}: its tensors differ from the first shard's")

    def __len__(self):
        return int(self.starts[-1])

    def locate(self, i):
        s = int(np.searchsorted(self.starts, i, side="right")) - 1
        return s, int(i - self.starts[s])

    def column(self, name):
        """One column over every shard, concatenated (a copy)."""
        return np.concatenate([np.asarray(t[name]) for t in self.shards])

    def row(self, i):
        s, r = self.locate(i)
        return {name: np.asarray(self.shards[s][name][r]) for name in self.columns}


class TripletSet(ColumnShards):
    def __init__(self, folder):
        super().__init__(folder, "navforge.triplets")
