#!/usr/bin/python3
"""Speaker training benchmark: train-speaker beside EnvDrop's speaker training in PyTorch, same
sizes, same inputs, same CPU threads, one script.

  bench_train_speaker.py --bin build/bin --shared ../shared [--iterations 40] [--rounds 3]

Both train EnvDrop's speaker at EnvDrop's size (batch 64, hidden 512, word embedding 256,
orientation features only: F = 128, as the issue's BLEU experiment) on R2R train with the R2R
vocabulary, by teacher forcing with Adam and gradient clipping at 40. The peer is EnvDrop's code
(r2r_src/model.py SpeakerEncoder / SoftDotAttention / SpeakerDecoder, speaker.py teacher_forcing)
restated: its decoder attention expands the encoder states to every word
(ctx.unsqueeze(1).expand(-1, L, -1, -1).contiguous()), as EnvDrop's does. It differs from EnvDrop
only where navforge's model does (docs/speaker.md): the decoder starts from the encoder's final
state rather than zeros (no FLOPs either way), and Adam replaces RMSprop. A second peer, "lean
torch", is the same model with the attention as one batched product, to show how much of the
ratio is EnvDrop's expansion and how much is the runtime.

Inputs: batches of 64 instructions drawn from R2R train, tokenized as EnvDrop does (BOS, words,
EOS, at most 80), paths of len(path) steps; the peer's features are random (the time does not
depend on their values, only on the shapes, which are the same). Time per iteration is taken
after --warmup iterations, from train-speaker's own progress lines (setup excluded).
"""
import argparse
import json
import os
import random
import re
import subprocess
import tempfile
import time

import torch
import torch.nn as nn

from envdrop_torch import SoftDotAttention, split_sentence

ANGLE = 128
MAX_INPUT = 80


def encode(text, index):
    ids = [index["<BOS>"]] + [index.get(w, index["<UNK>"]) for w in split_sentence(text)] + [index["<EOS>"]]
    if len(ids) > MAX_INPUT:
        ids = ids[:MAX_INPUT - 1] + [index["<EOS>"]]
    return ids


class SpeakerEncoder(nn.Module):
    def __init__(self, feature_size, hidden, dropout):
        super().__init__()
        self.hidden, self.feature_size = hidden, feature_size
        self.lstm = nn.LSTM(feature_size, hidden // 2, 1, batch_first=True, bidirectional=True)
        self.drop = nn.Dropout(dropout)
        self.attention_layer = SoftDotAttention(hidden, feature_size)
        self.post_lstm = nn.LSTM(hidden, hidden // 2, 1, batch_first=True, bidirectional=True)

    def forward(self, actions, feature, lengths):
        packed = nn.utils.rnn.pack_padded_sequence(actions, lengths, batch_first=True, enforce_sorted=False)
        ctx, _ = self.lstm(packed)
        ctx = self.drop(nn.utils.rnn.pad_packed_sequence(ctx, batch_first=True, total_length=actions.size(1))[0])
        b, t, _ = ctx.size()
        x, _ = self.attention_layer(ctx.contiguous().view(-1, self.hidden), feature.view(b * t, -1, self.feature_size))
        x = self.drop(x.view(b, t, -1))
        out, (hn, cn) = self.post_lstm(nn.utils.rnn.pack_padded_sequence(x, lengths, batch_first=True, enforce_sorted=False))
        out = nn.utils.rnn.pad_packed_sequence(out, batch_first=True, total_length=t)[0]
        return self.drop(out), torch.cat([hn[0], hn[1]], -1)[None], torch.cat([cn[0], cn[1]], -1)[None]


class SpeakerDecoder(nn.Module):
    def __init__(self, vocab, emb, hidden, dropout, lean):
        super().__init__()
        self.hidden, self.lean = hidden, lean
        self.embedding = nn.Embedding(vocab, emb, 0)
        self.lstm = nn.LSTM(emb, hidden, batch_first=True)
        self.drop = nn.Dropout(dropout)
        self.attention_layer = SoftDotAttention(hidden, hidden)
        self.projection = nn.Linear(hidden, vocab)

    def forward(self, words, ctx, ctx_mask, h0, c0):
        x, _ = self.lstm(self.drop(self.embedding(words)), (h0, c0))
        x = self.drop(x)
        b, l = words.size()
        if self.lean:  # the same attention as one batched product over the L words
            a = self.attention_layer
            scores = torch.bmm(a.linear_in(x), ctx.transpose(1, 2)).masked_fill(ctx_mask[:, None], -float("inf"))
            weighted = torch.bmm(torch.softmax(scores, -1), ctx)
            x = torch.tanh(a.linear_out(torch.cat((weighted, x), -1)))
        else:  # EnvDrop: every word gets its own copy of the encoder states
            x = self.attention_layer(
                x.contiguous().view(b * l, self.hidden),
                ctx.unsqueeze(1).expand(-1, l, -1, -1).contiguous().view(b * l, -1, self.hidden),
                mask=ctx_mask.unsqueeze(1).expand(-1, l, -1).contiguous().view(b * l, -1))[0].view(b, l, self.hidden)
        return self.projection(self.drop(x))


def peer_seconds_per_iteration(batches, vocab_size, args, lean):
    torch.manual_seed(0)
    enc = SpeakerEncoder(ANGLE, 512, 0.6)
    dec = SpeakerDecoder(vocab_size, 256, 512, 0.6, lean)
    params = list(enc.parameters()) + list(dec.parameters())
    opt = torch.optim.Adam(params, lr=1e-4)
    loss_fn = nn.CrossEntropyLoss(ignore_index=0)
    times = []
    for k, (steps, seqs) in enumerate(batches[:args.warmup + args.iterations]):
        t0 = time.perf_counter()
        b, t, l = len(seqs), max(steps), max(len(s) for s in seqs)
        actions = torch.rand(b, t, ANGLE)
        feature = torch.rand(b, t, 36, ANGLE)
        lengths = torch.tensor(steps)
        insts = torch.zeros(b, l, dtype=torch.long)
        for i, s in enumerate(seqs):
            insts[i, :len(s)] = torch.tensor(s)
        mask = torch.arange(t)[None] >= lengths[:, None]
        ctx, h0, c0 = enc(actions, feature, lengths)
        logits = dec(insts[:, :-1], ctx, mask, h0, c0)
        loss = loss_fn(logits.permute(0, 2, 1), insts[:, 1:])
        opt.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(params, 40.0)
        opt.step()
        if k >= args.warmup:
            times.append(time.perf_counter() - t0)
    return sum(times) / len(times)


def flops_per_iteration(batches, vocab_size, h=512, e=256, f=ANGLE):
    """Multiply-adds x 2 of one forward pass, x 3 for forward + backward (two products per
    forward product), over the padded shapes both implementations compute."""
    hh, total = h // 2, 0.0
    for steps, seqs in batches:
        b, t, l = len(seqs), max(steps), max(len(q) for q in seqs) - 1
        enc = 2 * 4 * hh * (f + hh) + h * f + 2 * 36 * f + (f + h) * h + 2 * 4 * hh * (h + hh)
        dec = 4 * h * (e + h) + h * h + 2 * t * h + 2 * h * h + h * vocab_size
        total += 3 * 2 * (b * t * enc + b * l * dec)
    return total / len(batches)


def gemm_gflops(n=1024, reps=20):
    a, b = torch.rand(n, n), torch.rand(n, n)
    a @ b
    t0 = time.perf_counter()
    for _ in range(reps):
        a @ b
    return 2 * n ** 3 * reps / (time.perf_counter() - t0) / 1e9


PROGRESS = re.compile(r"iteration (\d+)/\d+ .*, (\d+) words, ([0-9.]+) s,")


def navforge_seconds_per_iteration(args, tmp):
    n = args.warmup + args.iterations
    cmd = [os.path.join(args.bin, "train-speaker"), "--connectivity", os.path.join(args.shared, "data/matterport/connectivity"),
           "--train", os.path.join(args.shared, "data/r2r/R2R_train.json"),
           "--vocab", os.path.join(args.shared, "data/r2r/train_vocab.txt"), "-o", os.path.join(tmp, "speaker"),
           "--iterations", str(n), "--log-every", str(args.warmup), "--val-every", str(n),
           "--threads", str(args.threads), "--batch", "64"]
    err = subprocess.run(cmd, check=True, capture_output=True, text=True).stderr
    marks = {int(m.group(1)): (int(m.group(2)), float(m.group(3))) for m in PROGRESS.finditer(err)}
    (w0, t0), (w1, t1) = marks[args.warmup], marks[n - n % args.warmup]
    its = (n - n % args.warmup) - args.warmup
    return (t1 - t0) / its, (w1 - w0) / its


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--shared", default="../shared")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--iterations", type=int, default=40, help="timed iterations (a multiple of --warmup)")
    ap.add_argument("--rounds", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    with open(os.path.join(args.shared, "data/r2r/train_vocab.txt")) as f:
        words = [w.rstrip("\n") for w in f]
    words += [] if "<BOS>" in words else ["<BOS>"]  # EnvDrop's Tokenizer adds it after the file's words
    index = {w: i for i, w in enumerate(words)}
    with open(os.path.join(args.shared, "data/r2r/R2R_train.json")) as f:
        samples = [(len(p["path"]), encode(text, index)) for p in json.load(f) for text in p["instructions"]]
    random.Random(0).shuffle(samples)
    need = args.warmup + args.iterations
    batches = [([s for s, _ in samples[i * 64:(i + 1) * 64]], [q for _, q in samples[i * 64:(i + 1) * 64]])
               for i in range(need)]
    timed = batches[args.warmup:]
    peer_words = sum(len(q) - 1 for _, seqs in timed for q in seqs) / args.iterations
    padded_words = sum(len(seqs) * (max(len(q) for q in seqs) - 1) for _, seqs in timed) / args.iterations
    flops = flops_per_iteration(timed, len(words))
    tmp = tempfile.mkdtemp(prefix="navforge-bench-train-speaker-")
    print("speaker training: EnvDrop's size (batch 64, hidden 512, embedding 256, F = 128 orientation only, "
          "vocab %d), R2R train, %d threads, %d iterations timed after %d" % (len(words), args.threads, args.iterations, args.warmup))
    print("  %.1f GFLOP per iteration (forward + backward over %.0f padded word positions, %.0f of them words)"
          % (flops / 1e9, padded_words, peer_words))
    for r in range(args.rounds):
        nav, nav_words = navforge_seconds_per_iteration(args, tmp)
        envdrop = peer_seconds_per_iteration(batches, len(words), args, lean=False)
        lean = peer_seconds_per_iteration(batches, len(words), args, lean=True)
        gemm = gemm_gflops()
        floor = flops / (gemm * 1e9)
        print("  round %d: train-speaker %.3f s/iteration (%.0f target words each); EnvDrop in torch %.3f s (%.0f words) "
              "-> ratio %.2fx; lean torch %.3f s -> ratio %.2fx" % (r + 1, nav, nav_words, envdrop, peer_words,
                                                                 envdrop / nav, lean, lean / nav))
        print("           GEMM (1024^2 float32, torch) %.1f GFLOP/s: train-speaker runs at %.2f of it; the whole iteration "
              "at the GEMM rate would take %.3f s, at most %.1fx the EnvDrop peer" % (gemm, floor / nav, floor, envdrop / floor))
    subprocess.run(["rm", "-rf", tmp], check=True)


if __name__ == "__main__":
    main()
