#!/usr/bin/python3
"""Writes the hand-made part of the fuzz seed corpus (fuzz/corpus/<target>/).

Run from the repository root with Debian's python3 (numpy):
    /usr/bin/python3 fuzz/make_seeds.py
The map-file seeds come from the robohop binary (see fuzz/README.md); inputs
the fuzzers found and merged are kept beside these.
"""
import io
import json
import os
import struct

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def put(target, name, data):
    d = os.path.join(ROOT, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def compress_counts(counts):
    """COCO's maskApi rleToString."""
    out = []
    for i, x in enumerate(counts):
        if i > 2:
            x -= counts[i - 2]
        more = True
        while more:
            c = x & 0x1F
            x >>= 5
            more = (x != -1) if (c & 0x10) else (x != 0)
            if more:
                c |= 0x20
            out.append(chr(c + 48))
    return "".join(out)


def column_major_counts(mask):
    flat = mask.T.reshape(-1).astype(np.uint8)
    counts, cur, run = [], 0, 0
    for v in flat:
        if v != cur:
            counts.append(run)
            run, cur = 0, v
        run += 1
    counts.append(run)
    return counts


def masks(h, w):
    yy, xx = np.mgrid[0:h, 0:w]
    yield "disc", (yy - h / 2) ** 2 + (xx - w / 2) ** 2 < (min(h, w) / 3) ** 2
    yield "left", xx < w // 3
    yield "empty", np.zeros((h, w), bool)
    yield "full", np.ones((h, w), bool)
    yield "checker", ((yy // 4 + xx // 4) % 2).astype(bool)


# rle_fuzz: 2-byte height, 2-byte width, counts string.
for name, m in masks(48, 64):
    h, w = m.shape
    put("rle_fuzz", name, struct.pack("<HH", h, w) + compress_counts(column_major_counts(m)).encode())
put("rle_fuzz", "tiny", struct.pack("<HH", 1, 1) + b"01")

# coco_rle_fuzz: SAM's automatic mask generator output (output_mode="coco_rle").
anns = []
for name, m in masks(48, 64):
    anns.append({"segmentation": {"size": [48, 64], "counts": compress_counts(column_major_counts(m))},
                 "area": int(m.sum()), "bbox": [0, 0, 64, 48], "predicted_iou": 0.9,
                 "stability_score": 0.95, "point_coords": [[32, 24]], "crop_box": [0, 0, 64, 48]})
put("coco_rle_fuzz", "sam_list.json", json.dumps(anns))
put("coco_rle_fuzz", "half_size.json", json.dumps([{"segmentation": {
    "size": [24, 32], "counts": compress_counts(column_major_counts(next(masks(24, 32))[1]))}}]))
put("coco_rle_fuzz", "annotations.json", json.dumps({"annotations": anns[:2]}))
put("coco_rle_fuzz", "uncompressed.json", json.dumps([{"segmentation": {"size": [48, 64], "counts": [100, 50, 2922]}}]))

# npy_fuzz: what numpy writes.
for name, a in [("f32_3x8", np.arange(24, dtype="<f4").reshape(3, 8)),
                ("f64_2x5", np.linspace(0, 1, 10).reshape(2, 5)),
                ("f32_0x4", np.zeros((0, 4), "<f4")),
                ("f32_fortran", np.asfortranarray(np.ones((3, 2), "<f4"))),
                ("i32_2x2", np.ones((2, 2), "<i4")),
                ("f32_1d", np.ones(6, "<f4"))]:
    buf = io.BytesIO()
    np.save(buf, a)
    put("npy_fuzz", name + ".npy", buf.getvalue())

# pano_json_fuzz: what `robohop pano` writes.
views = [{"yaw_deg": 360.0 * i / 4, "pitch_deg": 0.0, "fov_deg": 90.0, "width": 64, "height": 48}
         for i in range(4)]
put("pano_json_fuzz", "four_views.json", json.dumps({
    "panorama": "/data/pano.png", "pano_width": 1024, "pano_height": 512,
    "views": [dict(v, file="frame_%03d.png" % i) for i, v in enumerate(views)]}, indent=2))

# clip_tokenizer_fuzz: text queries.
for i, t in enumerate(["the closest seat to the coffee shop", "a photo of a SOFA.",
                       "Tom's café — 2 chairs &amp; 1 table", "ΣΊΣΥΦΟΣ İstanbul ß",
                       "  lots\tof\n whitespace  ", "emoji 🪑🛋️ and 中文 text", "x" * 300]):
    put("clip_tokenizer_fuzz", "text%d" % i, t)

# llm_reply_fuzz: chat-completions bodies.
def reply(content):
    return json.dumps({"id": "x", "object": "chat.completion",
                       "choices": [{"index": 0, "message": {"role": "assistant", "content": content},
                                    "finish_reason": "stop"}]})
put("llm_reply_fuzz", "bare", reply('{"target": "seat", "reference": "coffee shop"}'))
put("llm_reply_fuzz", "fenced", reply('Sure:\n```json\n{"target": "chair", "reference": "door"}\n```'))
put("llm_reply_fuzz", "prose", reply('The answer is {"target": "lamp", "reference": ""} as asked.'))
put("llm_reply_fuzz", "no_choices", json.dumps({"error": {"message": "rate limited"}}))
