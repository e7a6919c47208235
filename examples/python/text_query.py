"""Text queries with your own CLIP: robohop ranks map nodes by the cosine of
their CLIP vectors (Map.set_clip) with a text embedding from your encoder (a
callable). The stand-ins below use the simulator's ground truth so the
example runs anywhere: a node's "image vector" is the histogram of object
categories under its mask, a text's vector the one-hot of its category.
Replace them with your CLIP image encoder pooled over each node's mask and
CLIP's text encoder.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/text_query.py [--seed 1] [--frames 12]
"""
import argparse

import numpy as np

import robohop
from robohop import sim


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--frames", type=int, default=12)
    args = ap.parse_args()

    world = sim.World(seed=args.seed)
    poses = [tuple(p) for p in world.teach_run()["poses"]][: args.frames]
    frames = [world.render(p) for p in poses]
    builder = robohop.MapBuilder()
    for f in frames:
        builder.add_frame(f.bgr)
    m = builder.build()

    categories = sorted({c for _, c in world.categories})
    index = {c: i for i, c in enumerate(categories)}
    # Stand-in CLIP image vectors: with CLIP, crop/mask each node's segment
    # (m.mask(node)) in its frame and run model.encode_image on it.
    vectors = np.zeros((m.num_nodes, len(categories)), np.float32)
    for node in range(m.num_nodes):
        ids = frames[int(m.node_frame[node])].instance_ids[m.mask(node)]
        for v, count in zip(*np.unique(ids, return_counts=True)):
            vectors[node, index[world.category_of(int(v))]] += count
    m.set_clip(vectors)

    # Stand-in CLIP text encoder: with CLIP,
    #   lambda text: model.encode_text(clip.tokenize([text]))[0].float().cpu().numpy()
    def encode(text):
        e = np.zeros(len(categories), np.float32)
        if text == "object":  # flag_stuff's "thing" label: any category but stuff
            e[[i for c, i in index.items() if c not in ("floor", "ceiling", "wall")]] = 1.0
        else:
            e[index[text]] = 1.0
        return e

    stuff = robohop.flag_stuff(m, encode)  # nodes nearer floor, ceiling or wall than "object"
    majority = vectors.argmax(1)
    shown = 0
    for category in categories:
        if category in ("floor", "ceiling", "wall") or not (majority == index[category]).any():
            continue
        nodes, scores = robohop.rank_nodes(m, category, encode, top_k=3, exclude=stuff)
        best = categories[majority[nodes[0]]]
        shown_scores = ", ".join(f"{s:.3f}" for s in scores)
        print(f"{category!r}: nodes {nodes.tolist()} (scores {shown_scores}), best shows {best!r}")
        if best != category:
            return 1
        shown += 1
    print(f"{shown} categories found; stuff flagged on {int(stuff.sum())} of {m.num_nodes} nodes")
    return 0 if shown else 1


if __name__ == "__main__":
    raise SystemExit(main())
