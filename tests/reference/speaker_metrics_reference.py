#!/usr/bin/python3
"""Independent scores for navforge's speaker metrics.

  speaker_metrics_reference.py cases.json

cases.json: [{"hyp": [tokens], "refs": [[tokens], ...]}, ...]. Prints one JSON object:
BLEU-1..4 from NLTK's corpus_bleu (closest reference length, no smoothing), BLEU-1..4 with the
shortest reference length (computed here from NLTK's modified precisions), and CIDEr-D written
from coco-caption's description (tf-idf n-grams 1..4, idf over the corpus' reference sets,
clipped, Gaussian length penalty sigma 6, x10).
"""
import json
import math
import sys
from collections import Counter

from nltk.translate.bleu_score import corpus_bleu, modified_precision


def ngrams(tokens, n):
    return Counter(tuple(tokens[i:i + n]) for i in range(len(tokens) - n + 1))


def bleu_shortest(cases):
    num = [0] * 4
    den = [0] * 4
    c = r = 0
    for case in cases:
        hyp, refs = case["hyp"], case["refs"]
        c += len(hyp)
        r += min(len(x) for x in refs)
        for n in range(1, 5):
            p = modified_precision(refs, hyp, n)
            num[n - 1] += p.numerator
            den[n - 1] += p.denominator
    bp = 0.0 if c == 0 else (1.0 if c > r else math.exp(1 - r / c))
    out = []
    for n in range(1, 5):
        ps = [num[k] / den[k] if den[k] else 0 for k in range(n)]
        out.append(0.0 if min(ps) == 0 else bp * math.exp(sum(math.log(p) for p in ps) / n))
    return out


def cider_d(cases, sigma=6.0):
    df = Counter()
    for case in cases:
        seen = set()
        for ref in case["refs"]:
            for n in range(1, 5):
                seen.update(ngrams(ref, n))
        df.update(seen)
    log_n = math.log(len(cases))

    def vec(tokens):
        v = [dict() for _ in range(4)]
        norm = [0.0] * 4
        length = 0
        for n in range(1, 5):
            for g, tf in ngrams(tokens, n).items():
                x = tf * (log_n - math.log(max(1.0, df[g])))
                v[n - 1][g] = x
                norm[n - 1] += x * x
                if n == 2:
                    length += tf
        return v, [math.sqrt(x) for x in norm], length

    total = 0.0
    for case in cases:
        hv, hn, hl = vec(case["hyp"])
        score = 0.0
        for ref in case["refs"]:
            rv, rn, rl = vec(ref)
            delta = hl - rl
            s = 0.0
            for n in range(4):
                val = sum(min(x, rv[n][g]) * rv[n][g] for g, x in hv[n].items() if g in rv[n])
                if hn[n] != 0 and rn[n] != 0:
                    val /= hn[n] * rn[n]
                s += val * math.exp(-(delta ** 2) / (2 * sigma ** 2))
            score += s / 4
        total += score / len(case["refs"]) * 10
    return total / len(cases)


def main():
    cases = json.load(open(sys.argv[1]))
    hyps = [c["hyp"] for c in cases]
    refs = [c["refs"] for c in cases]
    closest = [corpus_bleu(refs, hyps, weights=tuple([1.0 / n] * n)) for n in range(1, 5)]
    print(json.dumps({"closest": closest, "shortest": bleu_shortest(cases), "cider_d": cider_d(cases)}))


if __name__ == "__main__":
    main()
