#!/usr/bin/env python3
"""An independent Python statement of bert-base-uncased's tokenizer (BERT's tokenization.py:
BasicTokenizer with do_lower_case, then WordpieceTokenizer), used to check navforge's C++
WordPiece. It relies on Python's own unicodedata, not on navforge's tables.

    wordpiece_reference.py VOCAB < texts.jsonl > ids.jsonl   (one JSON string per line in,
                                                               one JSON list of ids per line out)
"""
import json
import sys
import unicodedata


def is_whitespace(c):
    return c in " \t\n\r" or unicodedata.category(c) == "Zs"


def is_control(c):
    if c in "\t\n\r":
        return False
    return unicodedata.category(c).startswith("C")


def is_punctuation(c):
    cp = ord(c)
    if 33 <= cp <= 47 or 58 <= cp <= 64 or 91 <= cp <= 96 or 123 <= cp <= 126:
        return True
    return unicodedata.category(c).startswith("P")


def is_cjk(cp):
    return (0x4E00 <= cp <= 0x9FFF or 0x3400 <= cp <= 0x4DBF or 0x20000 <= cp <= 0x2A6DF
            or 0x2A700 <= cp <= 0x2B73F or 0x2B740 <= cp <= 0x2B81F or 0x2B820 <= cp <= 0x2CEAF
            or 0xF900 <= cp <= 0xFAFF or 0x2F800 <= cp <= 0x2FA1F)


def basic_tokenize(text):
    text = "".join(" " if is_whitespace(c) else c for c in text
                   if not (ord(c) == 0 or ord(c) == 0xFFFD or is_control(c)))
    text = "".join(" %s " % c if is_cjk(ord(c)) else c for c in text)
    out = []
    for token in text.strip().split():
        token = token.lower()
        token = "".join(c for c in unicodedata.normalize("NFD", token) if unicodedata.category(c) != "Mn")
        piece = ""
        for c in token:
            if is_punctuation(c):
                if piece:
                    out.append(piece)
                piece = ""
                out.append(c)
            else:
                piece += c
        if piece:
            out.append(piece)
    return " ".join(out).split()


def wordpiece(word, vocab):
    if len(word) > 100:
        return ["[UNK]"]
    out, start = [], 0
    while start < len(word):
        end, cur = len(word), None
        while start < end:
            sub = word[start:end]
            if start > 0:
                sub = "##" + sub
            if sub in vocab:
                cur = sub
                break
            end -= 1
        if cur is None:
            return ["[UNK]"]
        out.append(cur)
        start = end
    return out


def main():
    with open(sys.argv[1], encoding="utf-8") as f:
        tokens = [line.rstrip("\n") for line in f]
    vocab = {t: i for i, t in enumerate(tokens)}
    for line in sys.stdin:
        text = json.loads(line)
        ids = [vocab[p] for w in basic_tokenize(text) for p in wordpiece(w, vocab)]
        print(json.dumps(ids))


if __name__ == "__main__":
    main()
