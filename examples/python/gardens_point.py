"""Map Gardens Point Walking (day_left), plan from the first to the last
frame, and draw the plan's segments on its frames.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/gardens_point.py ../shared/data/gardens_point/day_left \\
        [--frames 200] [-o plan.png]
"""
import argparse
import pathlib

import numpy as np

import robohop


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder")
    ap.add_argument("--frames", type=int, default=200, help="the first N images")
    ap.add_argument("-o", "--output", default="plan.png")
    args = ap.parse_args()

    paths = sorted(pathlib.Path(args.folder).glob("*.jpg"))[: args.frames]
    m = robohop.build_map(paths)  # as `robohop map`, on all cores
    print(m)
    planner = robohop.Planner(m)
    plan = planner.plan(planner.nodes_of_frame(0), planner.nodes_of_frame(m.num_frames - 1))
    print(f"plan: {plan.status}, {plan.cost} hops, {len(plan.nodes)} nodes in {len(plan.tracks)} tracks")

    # One tile per track: its first frame with the track's first segment tinted.
    tiles = []
    for first, last in plan.tracks[:8]:
        node = int(plan.nodes[first])
        image = robohop.read_image(paths[m.node_frame[node]])
        h, w = m.frame_size(0)[1], m.frame_size(0)[0]
        image = image[:: max(1, image.shape[0] // h), :: max(1, image.shape[1] // w)][:h, :w].copy()
        mask = m.mask(node)[: image.shape[0], : image.shape[1]]
        image[mask] = (0.5 * image[mask] + [0, 0, 127]).astype(np.uint8)
        tiles.append(image)
    robohop.write_image(args.output, np.concatenate(tiles, axis=1))
    print(f"figure written to {args.output}")
    return 0 if plan.found else 1


if __name__ == "__main__":
    raise SystemExit(main())
