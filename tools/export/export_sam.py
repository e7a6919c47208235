#!/usr/bin/env python3
"""Export Segment Anything (facebookresearch/segment-anything) as a robohop
"sam" model folder, for robohop's C++ automatic mask generator.

  pip install git+https://github.com/facebookresearch/segment-anything.git
  python3 export_sam.py --model vit_b --checkpoint sam_vit_b_01ec64.pth -o models/sam_vit_b
  python3 export_sam.py --model vit_h --checkpoint sam_vit_h_4b8939.pth -o models/sam_vit_h

The folder holds
  image_encoder.pt   [1, 3, 1024, 1024] (RGB, (x - pixel_mean) / pixel_std,
                     zero-padded bottom-right) -> image embeddings [1, 256, 64, 64]
  prompt_decoder.pt  (image embeddings [1, 256, 64, 64], point_coords [B, 1, 2]
                     (x, y) in the 1024-resized input frame, point_labels [B, 1]
                     float) -> (low-res mask logits [B, 3, 256, 256],
                     iou_predictions [B, 3])  (prompt_encoder + mask_decoder,
                     multimask_output=True, no box/mask prompt)
  model.json
Use --device cuda to trace on a GPU (the files then load on either device).
"""
import argparse
import json
import os

import torch

from robohop_export import FORMAT, VERSION

HERE = os.path.dirname(os.path.abspath(__file__))

SAM_PIXEL_MEAN = [123.675, 116.28, 103.53]
SAM_PIXEL_STD = [58.395, 57.12, 57.375]
ENCODER_SIZE = 1024


class SamImageEncoder(torch.nn.Module):
    """sam.image_encoder on a preprocessed [1, 3, 1024, 1024] input."""

    def __init__(self, sam):
        super().__init__()
        self.image_encoder = sam.image_encoder

    def forward(self, x):
        return self.image_encoder(x)


class SamPromptDecoder(torch.nn.Module):
    """sam.prompt_encoder + sam.mask_decoder for B single-point prompts, as
    SamPredictor.predict_torch(point_coords[:, None], labels[:, None],
    multimask_output=True, return_logits=True) before upsampling."""

    def __init__(self, sam):
        super().__init__()
        self.prompt_encoder = sam.prompt_encoder
        self.mask_decoder = sam.mask_decoder

    def forward(self, image_embeddings, point_coords, point_labels):
        sparse, dense = self.prompt_encoder(points=(point_coords, point_labels), boxes=None,
                                            masks=None)
        low_res_masks, iou_predictions = self.mask_decoder(
            image_embeddings=image_embeddings,
            image_pe=self.prompt_encoder.get_dense_pe(),
            sparse_prompt_embeddings=sparse,
            dense_prompt_embeddings=dense,
            multimask_output=True,
        )
        return low_res_masks, iou_predictions


def decoder_probe(embed_dim, embed_size, batch, device="cpu"):
    emb = torch.randn(1, embed_dim, embed_size, embed_size, device=device)
    coords = torch.rand(batch, 1, 2, device=device) * ENCODER_SIZE
    labels = torch.ones(batch, 1, device=device)
    return emb, coords, labels


def _check(name, got, want):
    if list(got) != list(want):
        raise SystemExit(f"self-check failed: {name} has shape {list(got)}, expected {list(want)}")


def write_sam_folder(out_dir, sam, name, embed_dim=256, embed_size=64, low_res=256,
                     device="cpu", overwrite=False, extra=None, fixed_batch=0):
    """Traces the two SAM roles of `sam` (an object with image_encoder,
    prompt_encoder and mask_decoder), saves them, reloads the files and
    checks the I/O layout (decoder batch 1, 2 and 5; or only fixed_batch
    when > 0: robohop then always sends that many points, padding the last
    batch) before writing model.json. Returns the manifest."""
    if os.path.exists(out_dir) and os.listdir(out_dir) and not overwrite:
        raise SystemExit(f"{out_dir} exists and is not empty (pass --overwrite)")
    os.makedirs(out_dir, exist_ok=True)
    encoder = SamImageEncoder(sam).eval().to(device)
    decoder = SamPromptDecoder(sam).eval().to(device)
    image = torch.randn(1, 3, ENCODER_SIZE, ENCODER_SIZE, device=device)
    with torch.no_grad():
        traced_enc = torch.jit.trace(encoder, image, check_trace=False)
        traced_enc.save(os.path.join(out_dir, "image_encoder.pt"))
        trace_batch = fixed_batch if fixed_batch > 0 else 2
        traced_dec = torch.jit.trace(decoder, decoder_probe(embed_dim, embed_size, trace_batch, device),
                                     check_trace=False)
        traced_dec.save(os.path.join(out_dir, "prompt_decoder.pt"))
        enc = torch.jit.load(os.path.join(out_dir, "image_encoder.pt"), map_location=device)
        _check("image_encoder output", enc(image).shape, [1, embed_dim, embed_size, embed_size])
        dec = torch.jit.load(os.path.join(out_dir, "prompt_decoder.pt"), map_location=device)
        for batch in ((fixed_batch,) if fixed_batch > 0 else (1, 2, 5)):
            probe = decoder_probe(embed_dim, embed_size, batch, device)
            masks, iou = dec(*probe)
            _check(f"prompt_decoder masks (batch {batch})", masks.shape, [batch, 3, low_res, low_res])
            _check(f"prompt_decoder iou_predictions (batch {batch})", iou.shape, [batch, 3])
            ref_masks, ref_iou = decoder(*probe)
            if not (torch.allclose(masks, ref_masks, atol=1e-3, rtol=1e-3)
                    and torch.allclose(iou, ref_iou, atol=1e-4, rtol=1e-3)):
                raise SystemExit(f"self-check failed: saved prompt_decoder differs from the eager "
                                 f"module at batch {batch} (tracing lost a dynamic shape)")
    manifest = {
        "format": FORMAT, "version": VERSION, "kind": "sam", "name": name,
        "files": {"image_encoder": "image_encoder.pt", "prompt_decoder": "prompt_decoder.pt"},
        "input_size": [ENCODER_SIZE, ENCODER_SIZE],
        "pixel_mean": SAM_PIXEL_MEAN, "pixel_std": SAM_PIXEL_STD,
        "feature_dim": embed_dim,
        "mask_threshold": 0.0,
        "decoder_batch": fixed_batch,
        "outputs": {
            "image_encoder": {"input": [1, 3, ENCODER_SIZE, ENCODER_SIZE],
                              "output": [1, embed_dim, embed_size, embed_size],
                              "note": "RGB, (x - pixel_mean) / pixel_std, longest side resized "
                                      "to 1024, zero-padded bottom-right"},
            "prompt_decoder": {"inputs": {"image_embeddings": [1, embed_dim, embed_size, embed_size],
                                          "point_coords": ["B", 1, 2], "point_labels": ["B", 1]},
                               "outputs": {"low_res_masks": ["B", 3, low_res, low_res],
                                           "iou_predictions": ["B", 3]},
                               "note": "point (x, y) in the 1024-resized input frame; "
                                       "multimask_output=True; logits"},
        },
    }
    manifest.update(extra or {})
    with open(os.path.join(out_dir, "model.json"), "w") as f:
        json.dump(manifest, f, indent=2)
    return manifest


CHECKPOINTS = {"vit_b": "sam_vit_b_01ec64.pth", "vit_l": "sam_vit_l_0b3195.pth",
               "vit_h": "sam_vit_h_4b8939.pth"}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", choices=sorted(CHECKPOINTS), default="vit_b")
    p.add_argument("--checkpoint", required=True,
                   help="official checkpoint, e.g. " + ", ".join(CHECKPOINTS.values()))
    p.add_argument("--device", default="cpu", help="trace on cpu or cuda")
    p.add_argument("--fixed-batch", type=int, default=0,
                   help="trace the decoder for exactly N points (use when the dynamic-batch "
                        "self-check fails; robohop pads the last batch)")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--overwrite", action="store_true")
    a = p.parse_args()
    from segment_anything import sam_model_registry  # the user's install
    sam = sam_model_registry[a.model](checkpoint=a.checkpoint).eval()
    m = write_sam_folder(a.output, sam, "sam_" + a.model, device=a.device, overwrite=a.overwrite,
                         fixed_batch=a.fixed_batch,
                         extra={"checkpoint": os.path.basename(a.checkpoint)})
    print(f"wrote {a.output}: {m['name']}")


if __name__ == "__main__":
    main()
