#!/usr/bin/env python3
"""Writes tiny deterministic robohop model folders for the tests, through the
real exporter logic (robohop_export.py) applied to stand-in modules that have
the official models' method signatures.

  /usr/bin/python3 tools/export/make_test_models.py OUTDIR

OUTDIR/dinov2_tiny  kind dinov2, patch 14, input 56x70 (4x5 grid), D = 5
OUTDIR/dino_tiny    kind dino (v1), patch 16, input 48x64 (3x4 grid), D = 5
    patch feature = [mean R, mean G, mean B of the normalized patch (RGB),
                     patch row, patch column]; pixel_mean 0, pixel_std 255
OUTDIR/clip_tiny    kind clip, input 32x32, D = 3, mean = std = 127.5
    image embedding = mean over pixels of the normalized RGB crop;
    text embedding = sum of the WORDS vectors of the words in the text
    (each word is one BPE token of the synthetic vocab written beside it)
OUTDIR/vocab.json   {word: token id} of the synthetic vocab
When this python has no torch, writes OUTDIR/SKIPPED with the reason.
"""
import gzip
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

# CLIP-space vectors of the tiny text encoder (D = 3, RGB-like directions).
WORDS = {
    "red": (1, -1, -1), "green": (-1, 1, -1), "blue": (-1, -1, 1), "yellow": (1, 1, -1),
    "white": (1, 1, 1), "black": (-1, -1, -1), "wall": (1, 1, 1), "floor": (-1, -1, -1),
    "ceiling": (1, 1, 0.9), "object": (0, 0, -1), "sofa": (1, 1, -1), "window": (-1, -1, 1),
    "chair": (-1, 1, -1), "door": (1, -1, -1),
}
NUM_MERGES = 49152 - 256 - 2


def bpe(word_symbols, ranks):
    """CLIP's BPE on a list of symbols (last one ends with </w>)."""
    w = list(word_symbols)
    while len(w) > 1:
        pairs = [(ranks.get((w[i], w[i + 1]), None), i) for i in range(len(w) - 1)]
        pairs = [p for p in pairs if p[0] is not None]
        if not pairs:
            break
        rank, _ = min(pairs)
        a, b = [k for k, v in ranks.items() if v == rank][0]
        out, i = [], 0
        while i < len(w):
            if i < len(w) - 1 and w[i] == a and w[i + 1] == b:
                out.append(a + b)
                i += 2
            else:
                out.append(w[i])
                i += 1
        w = out
    return w


def synthetic_vocab(path):
    """A CLIP-format BPE file in which every WORDS entry is one token."""
    merges, ranks, ids = [], {}, {}
    for word in WORDS:
        symbols = list(word[:-1]) + [word[-1] + "</w>"]
        toks = bpe(symbols, ranks)
        while len(toks) > 1:
            pair = (toks[0], toks[1])
            if pair not in ranks:
                ranks[pair] = len(merges)
                merges.append(pair)
            toks = [toks[0] + toks[1]] + toks[2:]
        ids[word] = 512 + ranks[pair] if len(word) > 1 else None
    i = 0
    while len(merges) < NUM_MERGES:
        merges.append((f"\u00a7{i}", "\u00a7"))
        i += 1
    with gzip.open(path, "wt", encoding="utf-8") as f:
        f.write("#version: 0.2 synthetic robohop test vocab\n")
        for a, b in merges:
            f.write(f"{a} {b}\n")
    return ids


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: make_test_models.py OUTDIR")
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    try:
        import torch
    except ImportError as e:
        with open(os.path.join(out, "SKIPPED"), "w") as f:
            f.write(f"{sys.executable} has no torch ({e}); install python3-torch\n")
        return
    import robohop_export as rx
    import stand_ins

    torch.manual_seed(0)
    m = rx.export_vit_patches(os.path.join(out, "dinov2_tiny"), "dinov2", "tiny_dinov2",
                              rx.DinoV2Patches(stand_ins.TinyDinoV2(14), -1), (56, 70), 14, 5,
                              layer=1, mean=[0, 0, 0], std=[255, 255, 255], overwrite=True)
    assert m["layer"] == 1
    rx.export_vit_patches(os.path.join(out, "dino_tiny"), "dino", "tiny_dino",
                          rx.DinoV1Patches(stand_ins.TinyDinoV1(16), -1), (48, 64), 16, 5,
                          layer=1, mean=[0, 0, 0], std=[255, 255, 255], overwrite=True)
    vocab = os.path.join(out, "bpe_tiny_vocab.txt.gz")
    ids = synthetic_vocab(vocab)
    table = torch.zeros(49408, 3)
    for word, v in WORDS.items():
        table[ids[word]] = torch.tensor(v, dtype=torch.float32)
    clip = stand_ins.TinyClip(table)
    rx.export_clip(os.path.join(out, "clip_tiny"), "tiny_clip", clip, 32, 3, vocab,
                   mean=[127.5] * 3, std=[127.5] * 3, overwrite=True)
    with open(os.path.join(out, "vocab.json"), "w") as f:
        json.dump(ids, f, indent=1)
    print(f"wrote test models to {out}")


if __name__ == "__main__":
    main()
