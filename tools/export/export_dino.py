#!/usr/bin/env python3
"""Export DINO v1 (facebookresearch/dino) as a robohop "dino" model folder.

  python3 export_dino.py --model dino_vits16 --input-size 224 288 -o models/dino_vits16
  python3 export_dino.py --model dino_vits16 --repo /path/to/dino \
      --checkpoint dino_deitsmall16_pretrain.pth -o models/dino_vits16    # offline

Models: dino_vits16, dino_vitb16, dino_vits8, dino_vitb8 (torch.hub, or a
local clone with --repo); the weights from torch.hub, or from a local
state_dict .pth with --checkpoint (built with pretrained=False: nothing is
downloaded). model.pt: normalized [B, 3, H, W] -> patch tokens
[B, (H/p)*(W/p), D] of the chosen block (CLS dropped).
"""
import argparse
import os

import robohop_export as rx

SPECS = {"dino_vits16": (16, 384), "dino_vitb16": (16, 768), "dino_vits8": (8, 384),
         "dino_vitb8": (8, 768)}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", default="dino_vits16", choices=sorted(SPECS))
    p.add_argument("--repo", help="local clone of facebookresearch/dino")
    p.add_argument("--checkpoint", help="local state_dict .pth (e.g. dino_deitsmall16_pretrain.pth, or a "
                   "training checkpoint's teacher): its weights, not torch.hub's download")
    p.add_argument("--layer", type=int, default=-1, help="block (0-based, -1 last)")
    p.add_argument("--input-size", type=int, nargs=2, default=[224, 288], metavar=("H", "W"))
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--overwrite", action="store_true")
    a = p.parse_args()
    patch, dim = SPECS[a.model]
    backbone = rx.load_backbone("facebookresearch/dino:main", a.repo, a.model, a.checkpoint)
    wrapper = rx.DinoV1Patches(backbone, a.layer)
    m = rx.export_vit_patches(a.output, "dino", a.model, wrapper, a.input_size, patch, dim,
                              wrapper.layer, overwrite=a.overwrite,
                              extra={"checkpoint": os.path.basename(a.checkpoint)} if a.checkpoint else None)
    print(f"wrote {a.output}: {m['name']} layer {m['layer']}, input {m['input_size']}")


if __name__ == "__main__":
    main()
