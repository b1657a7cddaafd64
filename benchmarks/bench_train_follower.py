#!/usr/bin/python3
"""Follower training benchmark: train-follower (bench-follower) beside EnvDrop's follower training
step restated in PyTorch, same sizes, same episodes, same CPU threads, one script.

  bench_train_follower.py --bin build/bin --shared ../shared [--iterations 10] [--rounds 3]

Both train EnvDrop's follower at EnvDrop's size: batch 64, hidden 512, word embedding 256, action
embedding 64, features 2048 + 128, by teacher forcing with Adam and gradient clipping at 40, on
R2R val_seen's instructions and paths. The peer restates airsplay/R2R-EnvDrop's
r2r_src/model.py (EncoderLSTM, SoftDotAttention, AttnDecoderLSTM) and the teacher-forced part of
agent.py's rollout: per step the decoder over 36 views and the candidates, the cross-entropy
summed and divided by the batch. Its candidates per step are the navigable neighbours of each gold
viewpoint (from the connectivity files). Its features are random tensors made before the clock
starts, and nothing of the environment is timed. navforge's time includes its environment (the
feature store reads, the candidates, the teacher). So the peer gets its inputs for free, and the
ratio is, if anything, in the peer's favour.

navforge's time is bench-follower's: the difference of an N- and a 2N-iteration run (set-up
excluded). Rounds alternate navforge and the peer; each side's best round is kept.
"""
import argparse
import json
import math
import os
import random
import re
import subprocess
import time

import torch
import torch.nn as nn

from envdrop_torch import SoftDotAttention, split_sentence

ANGLE = 128
FEATURE = 2048 + ANGLE
MAX_INPUT = 80


class EncoderLSTM(nn.Module):
    def __init__(self, vocab, emb=256, hidden=256, dropout=0.5):
        super().__init__()
        self.embedding = nn.Embedding(vocab, emb, padding_idx=0)
        self.drop = nn.Dropout(dropout)
        self.lstm = nn.LSTM(emb, hidden, batch_first=True, bidirectional=True)
        self.encoder2decoder = nn.Linear(2 * hidden, 2 * hidden)

    def forward(self, words, lengths):
        packed = nn.utils.rnn.pack_padded_sequence(self.drop(self.embedding(words)), lengths, batch_first=True,
                                                   enforce_sorted=False)
        out, (h, c) = self.lstm(packed)
        h_t, c_t = torch.cat((h[-1], h[-2]), 1), torch.cat((c[-1], c[-2]), 1)
        ctx, _ = nn.utils.rnn.pad_packed_sequence(out, batch_first=True)
        return self.drop(ctx), torch.tanh(self.encoder2decoder(h_t)), c_t


class AttnDecoderLSTM(nn.Module):
    def __init__(self, aemb=64, hidden=512, dropout=0.5, featdropout=0.3):
        super().__init__()
        self.embedding = nn.Sequential(nn.Linear(ANGLE, aemb), nn.Tanh())
        self.drop = nn.Dropout(dropout)
        self.drop_env = nn.Dropout(featdropout)
        self.lstm = nn.LSTMCell(aemb + FEATURE, hidden)
        self.feat_att_layer = SoftDotAttention(hidden, FEATURE)
        self.attention_layer = SoftDotAttention(hidden, hidden)
        self.candidate_att_layer = SoftDotAttention(hidden, FEATURE)

    def forward(self, action, feature, cand_feat, prev_h1, c_0, ctx, ctx_mask):
        action_embeds = self.drop(self.embedding(action))
        feature = torch.cat((self.drop_env(feature[..., :-ANGLE]), feature[..., -ANGLE:]), -1)
        attn_feat, _ = self.feat_att_layer(self.drop(prev_h1), feature, output_tilde=False)
        h_1, c_1 = self.lstm(torch.cat((action_embeds, attn_feat), 1), (prev_h1, c_0))
        h_tilde, _ = self.attention_layer(self.drop(h_1), ctx, ctx_mask)
        cand_feat = torch.cat((self.drop_env(cand_feat[..., :-ANGLE]), cand_feat[..., -ANGLE:]), -1)
        _, logit = self.candidate_att_layer(self.drop(h_tilde), cand_feat, output_prob=False)
        return h_1, c_1, logit, h_tilde


def episodes(shared):
    """(word ids, per step: the number of candidates, the teacher's index) of every val_seen instruction."""
    with open(os.path.join(shared, "data", "r2r", "train_vocab.txt")) as f:
        words = [w.strip() for w in f]
    index = {w: i for i, w in enumerate(words)}
    conn = os.path.join(shared, "data", "matterport", "connectivity")
    neighbours = {}
    with open(os.path.join(shared, "data", "r2r", "R2R_val_seen.json")) as f:
        data = json.load(f)
    out = []
    for p in data:
        if p["scan"] not in neighbours:
            with open(os.path.join(conn, f"{p['scan']}_connectivity.json")) as f:
                vps = json.load(f)
            neighbours[p["scan"]] = {
                v["image_id"]: [vps[j]["image_id"] for j, u in enumerate(v["unobstructed"]) if u and vps[j]["included"]]
                for v in vps if v["included"]}
        nb = neighbours[p["scan"]]
        steps = []
        for t, vp in enumerate(p["path"]):
            k = len(nb[vp])
            steps.append((k, nb[vp].index(p["path"][t + 1]) if t + 1 < len(p["path"]) else k))  # STOP is last
        for text in p["instructions"]:
            ids = [index.get(w, index["<UNK>"]) for w in split_sentence(text)][:MAX_INPUT - 1] + [index["<EOS>"]]
            out.append((ids, steps))
    return out, len(words)


def peer_batches(eps, batch, n, seed):
    rng = random.Random(seed)
    batches = []
    for _ in range(n):
        part = rng.sample(eps, batch)
        L = max(len(w) for w, _ in part)
        words = torch.zeros(batch, L, dtype=torch.long)
        for b, (w, _) in enumerate(part):
            words[b, :len(w)] = torch.tensor(w)
        lengths = torch.tensor([len(w) for w, _ in part])
        T = max(len(s) for _, s in part)
        K = max(k for _, s in part for k, _ in s) + 1
        steps = []
        for t in range(T):
            target = torch.full((batch,), -100, dtype=torch.long)
            valid = torch.zeros(batch, K, dtype=torch.bool)
            for b, (_, s) in enumerate(part):
                if t < len(s):
                    target[b] = s[t][1]
                    valid[b, :s[t][0] + 1] = True
                else:
                    valid[b, 0] = True
            steps.append((torch.rand(batch, 36, FEATURE), torch.rand(batch, K, FEATURE), ~valid, target,
                          torch.rand(batch, ANGLE)))
        batches.append((words, lengths, steps))
    return batches


def peer_seconds_per_iteration(batches, vocab, warmup):
    torch.manual_seed(0)
    encoder, decoder = EncoderLSTM(vocab), AttnDecoderLSTM()
    params = list(encoder.parameters()) + list(decoder.parameters())
    opt = torch.optim.Adam(params, lr=1e-4)
    criterion = nn.CrossEntropyLoss(ignore_index=-100, reduction="sum")
    t0 = None
    for i, (words, lengths, steps) in enumerate(batches):
        if i == warmup:
            t0 = time.perf_counter()
        opt.zero_grad()
        ctx, h_t, c_t = encoder(words, lengths)
        ctx_mask = torch.arange(ctx.size(1)).unsqueeze(0) >= lengths.unsqueeze(1)
        h1, loss = h_t, 0.0
        for feature, cand, invalid, target, angle in steps:
            h_t, c_t, logit, h1 = decoder(angle, feature, cand, h1, c_t, ctx, ctx_mask)
            loss = loss + criterion(logit.masked_fill(invalid, -float("inf")), target)
        (loss / words.size(0)).backward()
        torch.nn.utils.clip_grad_norm_(encoder.parameters(), 40.0)
        torch.nn.utils.clip_grad_norm_(decoder.parameters(), 40.0)
        opt.step()
    return (time.perf_counter() - t0) / (len(batches) - warmup)


def navforge_seconds_per_iteration(args):
    out = subprocess.run([os.path.join(args.bin, "bench-follower"), "--shared", args.shared, "--threads",
                          str(args.threads), "--iterations", str(args.iterations)],
                         check=True, capture_output=True, text=True).stdout
    return 1.0 / float(re.search(r"([0-9.]+) iterations/s", out).group(1)), out.strip()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--shared", default="../shared")
    ap.add_argument("--iterations", type=int, default=10)
    ap.add_argument("--warmup", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    eps, vocab = episodes(args.shared)
    batches = peer_batches(eps, 64, args.iterations + args.warmup, 1)
    mean_steps = sum(len(steps) for _, _, steps in batches) / len(batches)
    print(f"{len(eps)} val_seen episodes; peer batches of 64, {mean_steps:.1f} steps (the longest path of each), "
          f"{args.threads} threads", flush=True)
    best_nav = best_peer = math.inf
    for r in range(args.rounds):
        nav, line = navforge_seconds_per_iteration(args)
        peer = peer_seconds_per_iteration(batches, vocab, args.warmup)
        best_nav, best_peer = min(best_nav, nav), min(best_peer, peer)
        print(f"round {r + 1}: train-follower {nav:.3f} s/iteration   EnvDrop in torch {peer:.3f} s/iteration   "
              f"ratio {peer / nav:.2f}x   ({line})", flush=True)
    print(f"best: train-follower {best_nav:.3f} s/iteration, EnvDrop in torch {best_peer:.3f}: "
          f"train-follower at {best_peer / best_nav:.2f}x EnvDrop")


if __name__ == "__main__":
    main()
