"""Pre-training shards (schema navforge.pretrain): the same batches as navforge's C++ reader.

Masking (docs/formats.md): for epoch e and record i, base = hash_combine(hash_combine(
hash_combine(seed, MASK_SALT), e), i); token j draws r_k = splitmix64(base + 3j + k), k = 0, 1, 2
(64-bit wrap-around). A non-special token inside the instruction is masked when
(r_0 >> 11) * 2^-53 < p; then r_1 % 10 < 8 -> [MASK], == 8 -> id r_2 % vocab_size, == 9 -> kept.
Labels are the original id where masked, -1 elsewhere.
"""
import math

import numpy as np

from .features import FeatureStore
from .triplets import ColumnShards

_U64 = np.uint64
SHUFFLE_SALT, ORDER_SALT, MASK_SALT = 0x73687566, 0x6f726472, 0x6d61736b


def splitmix64(x):
    x = np.asarray(x, dtype=_U64)
    with np.errstate(over="ignore"):
        x = x + _U64(0x9E3779B97F4A7C15)
        x = (x ^ (x >> _U64(30))) * _U64(0xBF58476D1CE4E5B9)
        x = (x ^ (x >> _U64(27))) * _U64(0x94D049BB133111EB)
        return x ^ (x >> _U64(31))


def hash_combine(a, b):
    return splitmix64(np.asarray(a, dtype=_U64) ^ splitmix64(b))


def orientation_features(reference_heading, layout="blocked"):
    """[36, 128] float32: sin/cos of each view's heading relative to reference_heading and of its
    elevation, computed with the C library's sin/cos in double precision like navforge's."""
    step = math.pi / 6
    out = np.empty((36, 128), dtype=np.float32)
    for ix in range(36):
        rel = (ix % 12) * step - reference_heading
        elev = (ix // 12 - 1) * step
        v = np.array([math.sin(rel), math.cos(rel), math.sin(elev), math.cos(elev)], dtype=np.float32)
        out[ix] = np.repeat(v, 32) if layout == "blocked" else np.tile(v, 32)
    return out


class PretrainReader(ColumnShards):
    OWN_TENSORS = ("input_ids", "num_tokens")  # the encoded instruction, beside the triplet columns

    def __init__(self, folder, feature_store=None, seed=0, mask_probability=0.15, layout="blocked",
                 shuffle_epochs=False):
        super().__init__(folder, "navforge.pretrain")
        extra = self.manifest["extra"]
        self.max_length = int(extra["max_length"])
        self.vocab_size = int(extra["vocab_size"])
        sp = extra["special_ids"]
        self.mask_id = int(sp["mask"])
        self.special_ids = np.array([sp[k] for k in ("pad", "unk", "cls", "sep", "mask")], dtype=np.int64)
        self.seed, self.mask_probability = int(seed), float(mask_probability)
        self.layout, self.shuffle_epochs = layout, shuffle_epochs
        self.store = None
        if feature_store is not None:
            self.store = feature_store if isinstance(feature_store, FeatureStore) else FeatureStore(feature_store)
            if self.store.keys != self.instructions.keys:
                raise ValueError(f"{self.store.folder}: its viewpoints are not those the triplets were made with")

    def epoch_order(self, epoch):
        """The global record indices of an epoch in visiting order."""
        n = len(self)
        if not self.shuffle_epochs or epoch == 0:
            return np.arange(n, dtype=np.int64)
        epoch_key = hash_combine(hash_combine(self.seed, ORDER_SALT), epoch)
        shard_keys = hash_combine(epoch_key, np.arange(len(self.shards), dtype=_U64))
        order = []
        for s in np.argsort(shard_keys, kind="stable"):
            rows = int(self.starts[s + 1] - self.starts[s])
            row_keys = hash_combine(shard_keys[s], np.arange(rows, dtype=_U64))
            order.append(self.starts[s] + np.argsort(row_keys, kind="stable"))
        return np.concatenate(order).astype(np.int64) if order else np.zeros(0, np.int64)

    def _locate_all(self, samples):
        """(shard, row) of every global index, at once."""
        s = np.searchsorted(self.starts, samples, side="right") - 1
        return s, samples - self.starts[s]

    def _gather(self, where, name):
        """Column `name` at the located rows: one fancy-indexed read per shard touched."""
        s, r = where
        first = self.shards[0][name]
        out = np.empty((len(s),) + first.shape[1:], first.dtype)
        for k in np.unique(s):
            m = s == k
            out[m] = self.shards[k][name][r[m]]
        return out

    def mask(self, ids, lengths, samples, epoch):
        """(input_ids, mlm_labels) int64 [B, L] for the given unmasked ids [B, L]."""
        ids = ids.astype(np.int64)
        B, L = ids.shape
        mask_seed = hash_combine(hash_combine(self.seed, MASK_SALT), epoch)
        base = hash_combine(mask_seed, np.asarray(samples, dtype=_U64))[:, None]
        j3 = (np.arange(L, dtype=_U64) * _U64(3))[None, :]
        with np.errstate(over="ignore"):
            r0, r1, r2 = (splitmix64(base + j3 + _U64(k)) for k in range(3))
        u = (r0 >> _U64(11)).astype(np.float64) * (1.0 / 9007199254740992.0)
        inside = np.arange(L)[None, :] < np.asarray(lengths)[:, None]
        masked = inside & ~np.isin(ids, self.special_ids) & (u < self.mask_probability)
        how = (r1 % _U64(10)).astype(np.int64)
        random_ids = (r2 % _U64(self.vocab_size)).astype(np.int64)
        out = ids.copy()
        out[masked & (how < 8)] = self.mask_id
        out[masked & (how == 8)] = random_ids[masked & (how == 8)]
        labels = np.where(masked, ids, -1)
        return out, labels

    def assemble(self, samples, epoch):
        """The batch of the given global record indices, masked for `epoch` (a dict of arrays)."""
        samples = np.asarray(samples, dtype=np.int64)
        where = self._locate_all(samples)
        ids = self._gather(where, "input_ids")
        lengths = self._gather(where, "num_tokens").astype(np.int64)
        input_ids, labels = self.mask(ids, lengths, samples, epoch)
        batch = {
            "sample": samples,
            "input_ids": input_ids,
            "mlm_labels": labels,
            "attention_mask": (np.arange(self.max_length)[None, :] < lengths[:, None]).astype(np.int64),
            "teacher_action": self._gather(where, "teacher_action").astype(np.int64),
            "teacher_view": self._gather(where, "teacher_view").astype(np.int64),
        }
        if self.store is not None:
            feats = self._gather(where, "feature_index")
            heads = self._gather(where, "heading")
            visual = np.empty((len(samples), 36, self.store.dim + 128), dtype=np.float32)
            for b in range(len(samples)):
                visual[b, :, :self.store.dim] = self.store.get(int(feats[b]))
                visual[b, :, self.store.dim:] = orientation_features(float(heads[b]), self.layout)
            batch["visual"] = visual
        return batch

    def batch(self, order, epoch, b, batch_size):
        """Batch b of an epoch order (the last one may be short)."""
        return self.assemble(order[b * batch_size:(b + 1) * batch_size], epoch)
