"""Parts of airsplay/R2R-EnvDrop restated in torch, shared by the benchmarks that run EnvDrop's
training beside navforge's (bench_train_speaker.py, bench_train_follower.py)."""
import re

import torch
import torch.nn as nn


def split_sentence(s):
    """EnvDrop's Tokenizer.split_sentence."""
    toks = []
    for word in [w.strip().lower() for w in re.split(r"(\W+)", s.strip()) if len(w.strip()) > 0]:
        if all(not c.isalnum() for c in word) and len(word) > 1 and not all(c == "." for c in word):
            toks += list(word)
        else:
            toks.append(word)
    return toks


class SoftDotAttention(nn.Module):
    """EnvDrop's r2r_src/model.py SoftDotAttention: returns (h̃ or the attended context, the
    attention weights or, with output_prob=False, the unnormalised scores)."""

    def __init__(self, query_dim, ctx_dim):
        super().__init__()
        self.linear_in = nn.Linear(query_dim, ctx_dim, bias=False)
        self.linear_out = nn.Linear(query_dim + ctx_dim, query_dim, bias=False)

    def forward(self, h, context, mask=None, output_tilde=True, output_prob=True):
        attn = torch.bmm(context, self.linear_in(h).unsqueeze(2)).squeeze(2)
        logit = attn
        if mask is not None:
            attn = attn.masked_fill(mask, -float("inf"))
        attn = torch.softmax(attn, 1)
        weighted = torch.bmm(attn.unsqueeze(1), context).squeeze(1)
        if not output_prob:
            attn = logit
        if output_tilde:
            return torch.tanh(self.linear_out(torch.cat((weighted, h), 1))), attn
        return weighted, attn
