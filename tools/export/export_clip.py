#!/usr/bin/env python3
"""Export CLIP as a robohop "clip" model folder (image encoder, text encoder,
BPE vocabulary).

  python3 export_clip.py --source openai --model ViT-B/32 -o models/clip_vitb32
  python3 export_clip.py --source open_clip --model ViT-B-16 --pretrained laion2b_s34b_b88k -o models/clip_vitb16

--source openai uses OpenAI's `clip` package (pip install
git+https://github.com/openai/CLIP), --source open_clip uses `open_clip_torch`.
image_encoder.pt: normalized [B, 3, S, S] -> [B, D]; text_encoder.pt: int64
tokens [B, 77] -> [B, D]; both before l2 normalization (robohop normalizes).
"""
import argparse
import os

import torch

import robohop_export as rx


def load_openai(name):
    import clip
    model, _ = clip.load(name, device="cpu", jit=False)
    vocab = os.path.join(os.path.dirname(clip.__file__), "bpe_simple_vocab_16e6.txt.gz")
    return model.float().eval(), model.visual.input_resolution, vocab


def load_open_clip(name, pretrained):
    import open_clip
    model, _, _ = open_clip.create_model_and_transforms(name, pretrained=pretrained, device="cpu")
    size = model.visual.image_size
    size = size[0] if isinstance(size, (tuple, list)) else size
    vocab = os.path.join(os.path.dirname(open_clip.__file__), "bpe_simple_vocab_16e6.txt.gz")
    return model.float().eval(), size, vocab


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--source", choices=["openai", "open_clip"], default="openai")
    p.add_argument("--model", default="ViT-B/32", help="openai: ViT-B/32, ViT-B/16; open_clip: ViT-B-32, ViT-B-16")
    p.add_argument("--pretrained", default="openai", help="open_clip pretrained tag")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--overwrite", action="store_true")
    a = p.parse_args()
    if a.source == "openai":
        model, size, vocab = load_openai(a.model)
    else:
        model, size, vocab = load_open_clip(a.model, a.pretrained)
    with torch.no_grad():
        dim = model.encode_image(torch.zeros(1, 3, size, size)).shape[-1]
    name = f"{a.source}:{a.model}" + (f":{a.pretrained}" if a.source == "open_clip" else "")
    m = rx.export_clip(a.output, name, model, size, int(dim), vocab, overwrite=a.overwrite)
    print(f"wrote {a.output}: {m['name']}, {size}x{size}, dim {dim}")


if __name__ == "__main__":
    main()
