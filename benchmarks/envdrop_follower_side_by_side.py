#!/usr/bin/env python3
"""EnvDrop's own follower training (airsplay/R2R-EnvDrop's r2r_src) on navforge_sim, for the
side-by-side curve in docs/follower.md (issue 28).

EnvDrop's code is not part of navforge: give this script a checkout (or the bare git folder that
`git clone --bare` or the search tool's fetch makes) with --envdrop. The script copies r2r_src
into a scratch folder (--work, outside the repository), links R2R's data and the connectivity
graphs there the way EnvDrop expects them (tasks/R2R/data, connectivity/), and runs EnvDrop's
Seq2SeqAgent.train / test / Evaluation.score unchanged. Three things are done from outside:

- `import MatterSim` resolves to navforge_sim (sys.modules), the two lines docs/simulator.md gives;
- EnvDrop calls .cuda() everywhere; on a machine without a GPU, Module.cuda and Tensor.cuda
  return their object unchanged and Tensor.cpu copies (as it does from a GPU), so the same code
  runs on the CPU;
- the image features are zero-width (36 x 0 per viewpoint), so the follower sees EnvDrop's
  128-d angle features only: the "orientation features only" setting of train-follower without
  --features.

Validation: greedy decoding (EnvDrop's test(feedback='argmax')) over all of R2R val seen every
--val-every iterations; one line per point: iteration, SR, SPL, TL, NE, OSR, seconds so far.

A run can be stopped and started again with the same command: after each validation point the
scratch folder gets resume.pt (EnvDrop's own Seq2SeqAgent.save of the three models and their
optimizers, the training batcher's order and position, and the Python, NumPy and torch random
states), and a run that finds one goes on from it, appending to the TSV (a finished run's too,
given a larger --iters). Seconds so far then
count the earlier sessions' time too.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time


def export_r2r_src(envdrop, dest):
    """r2r_src of a work tree or of a bare git folder into dest."""
    os.makedirs(dest, exist_ok=True)
    if os.path.isdir(os.path.join(envdrop, "r2r_src")):
        for name in os.listdir(os.path.join(envdrop, "r2r_src")):
            if name.endswith(".py"):
                shutil.copy(os.path.join(envdrop, "r2r_src", name), dest)
        return
    names = subprocess.check_output(["git", "--git-dir", envdrop, "ls-tree", "--name-only", "HEAD", "r2r_src/"],
                                    text=True).split()
    for path in names:
        if path.endswith(".py"):
            text = subprocess.check_output(["git", "--git-dir", envdrop, "show", "HEAD:" + path])
            with open(os.path.join(dest, os.path.basename(path)), "wb") as f:
                f.write(text)


def link(src, dst):
    if os.path.lexists(dst):
        os.remove(dst)
    os.symlink(os.path.abspath(src), dst)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--envdrop", required=True, help="R2R-EnvDrop checkout or bare git folder")
    ap.add_argument("--work", required=True, help="scratch folder (outside the repository)")
    ap.add_argument("--shared", default=os.environ.get("NAVFORGE_SHARED", "../shared"))
    ap.add_argument("--module", default="build/python", help="folder of the built navforge_sim module")
    ap.add_argument("--feedback", default="sample", choices=["sample", "teacher"])
    ap.add_argument("--iters", type=int, default=3000)
    ap.add_argument("--val-every", type=int, default=500)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", required=True, help="TSV of the validation points")
    ap.add_argument("envdrop_args", nargs="*", help="EnvDrop's own flags after --, e.g. --optim adam --lr 1e-4")
    a = ap.parse_args()

    module_dir = os.path.abspath(a.module)
    shared = os.path.abspath(a.shared)
    out = os.path.abspath(a.out)
    work = os.path.abspath(a.work)
    os.makedirs(os.path.join(work, "tasks", "R2R"), exist_ok=True)
    export_r2r_src(os.path.abspath(a.envdrop), os.path.join(work, "r2r_src"))
    link(os.path.join(shared, "data", "r2r"), os.path.join(work, "tasks", "R2R", "data"))
    link(os.path.join(shared, "data", "matterport", "connectivity"), os.path.join(work, "connectivity"))
    os.chdir(work)

    import numpy as np
    import torch
    torch.set_num_threads(a.threads)
    torch.nn.Module.cuda = lambda self, *args, **kwargs: self
    torch.Tensor.cuda = lambda self, *args, **kwargs: self
    # On a GPU, .cpu() is a copy, and EnvDrop relies on it: rollout() writes -1 into
    # a_t.cpu().numpy() while a_t (the teacher's labels under teacher forcing) is still needed by
    # the loss's backward. On the CPU, .cpu() would return a_t itself, so it copies here too.
    torch.Tensor.cpu = lambda self, *args, **kwargs: self.clone()
    sys.path.insert(0, module_dir)
    import navforge_sim
    sys.modules["MatterSim"] = navforge_sim
    sys.path.insert(0, os.path.join(work, "r2r_src"))
    sys.argv = [sys.argv[0], "--train", "listener", "--name", f"side_{a.feedback}_{a.seed}",
                "--feedback", a.feedback] + a.envdrop_args
    import random
    from param import args          # EnvDrop's options, parsed from the sys.argv above
    from utils import read_vocab, Tokenizer
    from env import R2RBatch
    from agent import Seq2SeqAgent
    from eval import Evaluation

    random.seed(a.seed)
    np.random.seed(a.seed)
    torch.manual_seed(a.seed)
    scans = set()
    for split in ("train", "val_seen"):
        with open(f"tasks/R2R/data/R2R_{split}.json") as f:
            scans |= {item["scan"] for item in json.load(f)}
    features = {}
    for scan in sorted(scans):
        with open(f"connectivity/{scan}_connectivity.json") as f:
            for node in json.load(f):
                features[f"{scan}_{node['image_id']}"] = np.zeros((36, 0), dtype=np.float32)

    args.views = 36                 # what EnvDrop's read_img_features sets from its TSV
    tok = Tokenizer(vocab=read_vocab(args.TRAIN_VOCAB), encoding_length=args.maxInput)
    train_env = R2RBatch(features, batch_size=args.batchSize, splits=["train"], tokenizer=tok)
    val_env = R2RBatch(features, batch_size=args.batchSize, splits=["val_seen"], tokenizer=tok)
    evaluator = Evaluation(["val_seen"], scans, tok)
    agent = Seq2SeqAgent(train_env, "", tok, args.maxAction)
    print(f"EnvDrop follower: feedback {a.feedback}, seed {a.seed}, {args}", flush=True)

    resume_path = os.path.join(work, "resume.pt")
    first, earlier_seconds = 0, 0.0
    if os.path.exists(resume_path) and os.path.exists(out) and not os.path.exists(out + ".partial"):
        os.replace(out, out + ".partial")  # a finished run, taken further (a larger --iters)
    if os.path.exists(resume_path) and os.path.exists(out + ".partial"):
        state = torch.load(resume_path)
        args.loadOptim = True
        agent.load(resume_path)
        train_env.data, train_env.ix = state["train_data"], state["train_ix"]
        random.setstate(state["random"])
        np.random.set_state(state["numpy"])
        torch.set_rng_state(state["torch"])
        first, earlier_seconds = state["iteration"], state["seconds"]
        print(f"resumed at iteration {first} from {resume_path}", flush=True)

    start = time.time() - earlier_seconds
    with open(out + ".partial", "a" if first else "w") as tsv:
        if not first:
            tsv.write("iteration\tsr\tspl\ttl\tne\tosr\tseconds\n")
        for done in range(first, a.iters, a.val_every):
            agent.env = train_env
            agent.train(min(a.val_every, a.iters - done), feedback=a.feedback)
            agent.env = val_env
            agent.test(use_dropout=False, feedback="argmax")
            score, _ = evaluator.score(agent.get_results())
            line = (f"{done + a.val_every}\t{score['success_rate']:.4f}\t{score['spl']:.4f}\t{score['lengths']:.3f}"
                    f"\t{score['nav_error']:.3f}\t{score['oracle_rate']:.4f}\t{time.time() - start:.0f}")
            print(line, flush=True)
            tsv.write(line + "\n")
            tsv.flush()
            agent.save(done, resume_path + ".tmp")
            state = torch.load(resume_path + ".tmp")
            state.update(iteration=done + a.val_every, seconds=time.time() - start, train_data=train_env.data,
                         train_ix=train_env.ix, random=random.getstate(), numpy=np.random.get_state(),
                         torch=torch.get_rng_state())
            torch.save(state, resume_path + ".tmp")
            os.replace(resume_path + ".tmp", resume_path)
    os.replace(out + ".partial", out)


if __name__ == "__main__":
    main()
