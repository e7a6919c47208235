#!/usr/bin/env python3
"""Export DINO v1 (facebookresearch/dino) as a robohop "dino" model folder.

  python3 export_dino.py --model dino_vits16 --input-size 224 288 -o models/dino_vits16

Models: dino_vits16, dino_vitb16, dino_vits8, dino_vitb8 (torch.hub, or a
local clone with --repo). model.pt: normalized [B, 3, H, W] -> patch tokens
[B, (H/p)*(W/p), D] of the chosen block (CLS dropped).
"""
import argparse

import torch

import robohop_export as rx

SPECS = {"dino_vits16": (16, 384), "dino_vitb16": (16, 768), "dino_vits8": (8, 384),
         "dino_vitb8": (8, 768)}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", default="dino_vits16", choices=sorted(SPECS))
    p.add_argument("--repo", help="local clone of facebookresearch/dino")
    p.add_argument("--layer", type=int, default=-1, help="block (0-based, -1 last)")
    p.add_argument("--input-size", type=int, nargs=2, default=[224, 288], metavar=("H", "W"))
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--overwrite", action="store_true")
    a = p.parse_args()
    patch, dim = SPECS[a.model]
    if a.repo:
        backbone = torch.hub.load(a.repo, a.model, source="local")
    else:
        backbone = torch.hub.load("facebookresearch/dino:main", a.model)
    wrapper = rx.DinoV1Patches(backbone.eval(), a.layer)
    m = rx.export_vit_patches(a.output, "dino", a.model, wrapper, a.input_size, patch, dim,
                              wrapper.layer, overwrite=a.overwrite)
    print(f"wrote {a.output}: {m['name']} layer {m['layer']}, input {m['input_size']}")


if __name__ == "__main__":
    main()
