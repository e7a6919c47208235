#!/usr/bin/env python3
"""Export DINOv2 (facebookresearch/dinov2) as a robohop "dinov2" model folder.

  python3 export_dinov2.py --model dinov2_vits14 --layer -1 --input-size 224 294 -o models/dinov2_vits14
  python3 export_dinov2.py --model dinov2_vitb14_reg --repo /path/to/dinov2 -o models/dinov2_vitb14_reg
  python3 export_dinov2.py --model dinov2_vits14 --repo /path/to/dinov2 \
      --checkpoint dinov2_vits14_pretrain.pth -o models/dinov2_vits14      # offline

Models: dinov2_vits14, dinov2_vitb14, dinov2_vitl14, dinov2_vitg14 and their
_reg variants (with registers). The code comes through torch.hub (GitHub or
its cache, or a local clone with --repo); the weights too, unless
--checkpoint names a local state_dict .pth (then the model is built with
pretrained=False and nothing is downloaded: with --repo, fully offline).
Debian 12's torch 1.13 needs a clone at commit b48308a, the last before
dinov2 used F.scaled_dot_product_attention (torch 2). The folder holds
model.pt: normalized [B, 3, H, W] -> patch tokens [B, (H/14)*(W/14), D] of
the chosen block.
"""
import argparse
import os

import robohop_export as rx

DIMS = {"vits14": 384, "vitb14": 768, "vitl14": 1024, "vitg14": 1536}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", default="dinov2_vits14")
    p.add_argument("--repo", help="local clone of facebookresearch/dinov2 (torch.hub source='local')")
    p.add_argument("--checkpoint", help="local state_dict .pth (e.g. dinov2_vits14_pretrain.pth): "
                   "its weights, not torch.hub's download")
    p.add_argument("--layer", type=int, default=-1, help="block whose patch tokens to export (0-based, -1 last)")
    p.add_argument("--input-size", type=int, nargs=2, default=[224, 294], metavar=("H", "W"),
                   help="network input, multiples of 14 (match your frames' aspect)")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--overwrite", action="store_true")
    a = p.parse_args()
    variant = a.model.replace("dinov2_", "").replace("_reg", "")
    if variant not in DIMS:
        raise SystemExit(f"unknown --model {a.model}")
    backbone = rx.load_backbone("facebookresearch/dinov2", a.repo, a.model, a.checkpoint)
    wrapper = rx.DinoV2Patches(backbone, a.layer)
    m = rx.export_vit_patches(a.output, "dinov2", a.model, wrapper, a.input_size, 14, DIMS[variant],
                              wrapper.layer, overwrite=a.overwrite,
                              extra={"checkpoint": os.path.basename(a.checkpoint)} if a.checkpoint else None)
    print(f"wrote {a.output}: {m['name']} layer {m['layer']}, input {m['input_size']}")


if __name__ == "__main__":
    main()
