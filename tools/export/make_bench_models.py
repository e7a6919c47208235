#!/usr/bin/env python3
"""Full-size architectures with random weights, as robohop model folders, for
bench/bench_models.cc (no downloads):

  /usr/bin/python3 tools/export/make_bench_models.py OUTDIR

OUTDIR/dinov2_vits14_random  ViT-S/14 (12 blocks, 384 wide, 6 heads) at
                             224x224: patch tokens [B, 256, 384]
OUTDIR/clip_vitb32_random    CLIP ViT-B/32 image encoder (224, 12 x 768)
                             and text transformer (77 tokens, 12 x 512,
                             causal), both projected to 512
The timings match the real models' (same shapes and op counts); the outputs
are meaningless.
"""
import os
import sys

import torch
from torch import nn

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_test_models  # noqa: E402  (synthetic CLIP-format vocab)
import robohop_export as rx  # noqa: E402


class Block(nn.Module):
    def __init__(self, dim, heads, causal_len=0):
        super().__init__()
        self.ln1, self.ln2 = nn.LayerNorm(dim), nn.LayerNorm(dim)
        self.attn = nn.MultiheadAttention(dim, heads, batch_first=True)
        self.mlp = nn.Sequential(nn.Linear(dim, 4 * dim), nn.GELU(), nn.Linear(4 * dim, dim))
        mask = torch.full((causal_len, causal_len), float("-inf")).triu(1) if causal_len else None
        self.register_buffer("mask", mask if mask is not None else torch.zeros(0), persistent=False)
        self.causal = causal_len > 0

    def forward(self, x):
        h = self.ln1(x)
        if self.causal:
            h = self.attn(h, h, h, attn_mask=self.mask, need_weights=False)[0]
        else:
            h = self.attn(h, h, h, need_weights=False)[0]
        x = x + h
        return x + self.mlp(self.ln2(x))


class ViT(nn.Module):
    """DINOv2-like ViT with get_intermediate_layers (patch tokens)."""

    def __init__(self, patch=14, dim=384, depth=12, heads=6, image=224):
        super().__init__()
        self.patch_embed = nn.Conv2d(3, dim, patch, patch)
        self.cls = nn.Parameter(torch.zeros(1, 1, dim))
        self.pos = nn.Parameter(torch.randn(1, 1 + (image // patch) ** 2, dim) * 0.02)
        self.blocks = nn.ModuleList([Block(dim, heads) for _ in range(depth)])
        self.norm = nn.LayerNorm(dim)

    def tokens(self, x):
        x = self.patch_embed(x).flatten(2).transpose(1, 2)
        return torch.cat([self.cls.expand(x.shape[0], -1, -1), x], dim=1) + self.pos

    def get_intermediate_layers(self, x, n=1, reshape=False, return_class_token=False, norm=True):
        x = self.tokens(x)
        want = list(range(len(self.blocks) - n, len(self.blocks))) if isinstance(n, int) else list(n)
        outs = []
        for i, blk in enumerate(self.blocks):
            x = blk(x)
            if i in want:
                outs.append(self.norm(x)[:, 1:])
        return tuple(outs)


class VisualB32(nn.Module):
    """CLIP ViT-B/32 image tower: CLS token, projected."""

    def __init__(self, embed):
        super().__init__()
        self.vit = ViT(patch=32, dim=768, depth=12, heads=12, image=224)
        self.proj = nn.Linear(768, embed, bias=False)

    def forward(self, x):
        x = self.vit.tokens(x)
        for blk in self.vit.blocks:
            x = blk(x)
        return self.proj(self.vit.norm(x[:, 0]))


class Clip(nn.Module):
    """CLIP ViT-B/32: encode_image / encode_text with OpenAI's layout."""

    def __init__(self, embed=512):
        super().__init__()
        self.visual = VisualB32(embed)
        self.token_embedding = nn.Embedding(49408, 512)
        self.positional = nn.Parameter(torch.randn(77, 512) * 0.01)
        self.text_blocks = nn.ModuleList([Block(512, 8, causal_len=77) for _ in range(12)])
        self.ln_final = nn.LayerNorm(512)
        self.text_proj = nn.Linear(512, embed, bias=False)

    def encode_image(self, x):
        return self.visual(x)

    def encode_text(self, tokens):
        x = self.token_embedding(tokens) + self.positional
        for blk in self.text_blocks:
            x = blk(x)
        x = self.ln_final(x)
        x = x[torch.arange(x.shape[0]), tokens.argmax(dim=-1)]
        return self.text_proj(x)


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: make_bench_models.py OUTDIR")
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    torch.manual_seed(0)
    with torch.no_grad():
        rx.export_vit_patches(os.path.join(out, "dinov2_vits14_random"), "dinov2", "vits14_random",
                              rx.DinoV2Patches(ViT().eval(), -1), (224, 224), 14, 384, layer=11,
                              overwrite=True)
        vocab = os.path.join(out, "bpe_bench_vocab.txt.gz")
        make_test_models.synthetic_vocab(vocab)
        rx.export_clip(os.path.join(out, "clip_vitb32_random"), "vitb32_random", Clip().eval(), 224, 512, vocab,
                       overwrite=True)
    print(f"wrote benchmark models to {out}")


if __name__ == "__main__":
    main()
