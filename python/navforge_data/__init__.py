"""Readers for navforge datasets, with numpy alone (and a PyTorch Dataset when torch is there).

    from navforge_data import PretrainReader
    r = PretrainReader("corpus/pretrain", "corpus/features", seed=0)
    order = r.epoch_order(0)
    batch = r.batch(order, epoch=0, b=0, batch_size=96)   # dict of numpy arrays

gives the same batches, bit for bit, as navforge's C++ reader (`pretrain-batches`). The formats
are in docs/formats.md of the navforge repository.
"""
from .safetensors import open_safetensors, read_manifest
from .features import FeatureStore
from .triplets import InstructionTable, TripletSet
from .pretrain import PretrainReader, orientation_features, splitmix64, hash_combine

__all__ = ["open_safetensors", "read_manifest", "FeatureStore", "InstructionTable", "TripletSet",
           "PretrainReader", "orientation_features", "splitmix64", "hash_combine"]

try:  # the PyTorch Dataset only where torch is importable
    from .torch_dataset import PretrainDataset  # noqa: F401
    __all__.append("PretrainDataset")
except ImportError:
    pass
