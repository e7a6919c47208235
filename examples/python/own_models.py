"""Bring your own segmenter and descriptor: robohop takes masks and
descriptors as numpy arrays. The stand-ins below are a few lines of numpy so
the example runs anywhere; replace them with SAM / FastSAM (masks) and
DINOv2 / CLIP (mask-pooled features) from your own PyTorch code.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/own_models.py [--frames 10]
"""
import argparse

import numpy as np

import robohop


def segment(image_rgb):
    """Stand-in segmenter -> (K, H, W) bool masks.

    With SAM:  masks = np.stack([r["segmentation"] for r in SamAutomaticMaskGenerator(sam).generate(image_rgb)])
    """
    h, w, _ = image_rgb.shape
    grey = image_rgb.mean(axis=2)
    levels = np.digitize(grey, np.quantile(grey, [0.33, 0.66]))       # 3 brightness levels
    cells = (np.arange(h)[:, None] * 2 // h) * 3 + np.arange(w)[None, :] * 3 // w  # 2 x 3 grid
    labels = cells * 3 + levels
    masks = np.stack([labels == k for k in np.unique(labels)])
    return masks[masks.reshape(len(masks), -1).mean(axis=1) >= 0.002]  # drop tiny segments


def describe(image_rgb, masks):
    """Stand-in descriptor -> (K, D) float32, one row per mask.

    With DINOv2: features = dinov2.forward_features(x)["x_norm_patchtokens"] (patch grid), then average
    the patch features under each (downsampled) mask.
    """
    pixels = image_rgb.reshape(-1, 3).astype(np.float32) / 255
    rows = []
    for mask in masks.reshape(len(masks), -1):
        p = pixels[mask]
        hist = np.histogramdd(p, bins=(4, 4, 4), range=[(0, 1)] * 3)[0].ravel()
        rows.append(np.concatenate([hist / max(len(p), 1), p.mean(axis=0), p.std(axis=0)]))
    return np.asarray(rows, dtype=np.float32)  # robohop l2-normalizes the rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=10)
    args = ap.parse_args()

    images = [im[:, :, ::-1].copy() for im in robohop.sim.demo_sequence(args.frames)]  # RGB, as PyTorch code has them
    builder = robohop.MapBuilder(threshold=0.9)
    for image in images:
        masks = segment(image)
        builder.add_frame(image, masks=masks, descriptors=describe(image, masks), rgb=True)
    m = builder.build()
    print(m)

    plan = robohop.Planner(m).plan(m.nodes_of_frame(0), m.nodes_of_frame(m.num_frames - 1))
    print(f"plan: {plan.status}, {plan.cost} hops, {len(plan.nodes)} nodes in {len(plan.tracks)} tracks")

    query = images[args.frames // 2]
    masks = segment(query)
    where = robohop.Localizer(m, threshold=0.9).localize(query, masks, describe(query, masks), rgb=True)
    print(f"query frame {args.frames // 2} localized to frame {where['frame']} ({where['votes']} votes)")
    return 0 if plan.found and where["frame"] is not None else 1


if __name__ == "__main__":
    raise SystemExit(main())
