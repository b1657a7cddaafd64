"""A PyTorch Dataset over pre-training shards: DataLoader(ds, batch_size=B, shuffle=False) gives
the batches of PretrainReader.batch (and of navforge's C++ reader) for the epoch set last."""
import numpy as np
import torch

from .pretrain import PretrainReader


class PretrainDataset(torch.utils.data.Dataset):
    def __init__(self, folder, feature_store=None, **reader_options):
        self.reader = PretrainReader(folder, feature_store, **reader_options)
        self.set_epoch(0)

    def set_epoch(self, epoch):
        self.epoch = epoch
        self.order = self.reader.epoch_order(epoch)

    def __len__(self):
        return len(self.order)

    def __getitem__(self, k):
        one = self.reader.assemble(self.order[k:k + 1], self.epoch)
        # np.array, not ascontiguousarray: that makes 0-d values 1-d, and batches [B, 1] instead of [B]
        return {name: torch.from_numpy(np.array(v[0])) for name, v in one.items()}
