#!/usr/bin/env python3
"""Writes tiny SAM and FastSAM stand-in model folders with KNOWN outputs for
robohop's C++ tests, through the real exporters (export_sam.write_sam_folder,
export_fastsam.write_fastsam_folder).

  /usr/bin/python3 tools/export/make_sam_test_models.py OUTDIR

OUTDIR/sam_tiny: SAM signatures (image_encoder; prompt_encoder(points,
  boxes, masks) + get_dense_pe(); mask_decoder(..., multimask_output)).
  For a point (x, y) of the 1024 frame, with u = x / 4, v = y / 4 (low-res
  256 grid) and the 64-cell centre cu = floor(u / 64) * 64 + 32 (same for v):
    mask 0: logits +10 on [cu-16, cu+16) x [cv-16, cv+16), -10 elsewhere,
            iou 0.9 + 0.09 * (u mod 64) / 64
    mask 1: +10 on the half-size-24 square, iou 0.5
    mask 2: +0.5 on the half-size-8 square (-10 elsewhere), iou 0.99
OUTDIR/sam_bad_decoder: decoder giving [B, 2, 256, 256] masks.
OUTDIR/sam_bad_encoder: encoder giving [1, 256, 32, 32].
OUTDIR/fastsam_tiny: input 64 x 64, protos [1, 32, 16, 16] (proto 0 = +10,
  proto 1 = -10, others 0); 4 anchors (cx, cy, w, h, score, coeffs):
    A (20, 30, 16, 16) 0.9 coeff proto 0;  B (21, 31, 16, 16) 0.8 proto 0;
    C (44, 40, 12, 20) 0.6 proto 0;        D (40, 20, 8, 8)   0.3 proto 0
OUTDIR/fastsam_bad: protos [1, 32, 8, 8].
When this python has no torch, writes OUTDIR/SKIPPED with the reason.
"""
import os
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: make_sam_test_models.py OUTDIR")
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    try:
        import torch  # noqa: F401
    except ImportError as e:
        with open(os.path.join(out, "SKIPPED"), "w") as f:
            f.write(f"no torch in {sys.executable}: {e}\n")
        return
    import sam_stand_ins as si
    import export_fastsam
    import export_sam

    for name in ("sam_tiny", "sam_bad_decoder", "sam_bad_encoder", "fastsam_tiny", "fastsam_bad"):
        shutil.rmtree(os.path.join(out, name), ignore_errors=True)
    export_sam.write_sam_folder(os.path.join(out, "sam_tiny"), si.TinySam(), "sam_tiny")
    export_sam.write_sam_folder(os.path.join(out, "sam_bad_decoder"), si.TinySam(), "sam_bad")
    si.save_traced(si.BadDecoder(), export_sam.decoder_probe(256, 64, 2),
                   os.path.join(out, "sam_bad_decoder", "prompt_decoder.pt"))
    export_sam.write_sam_folder(os.path.join(out, "sam_bad_encoder"), si.TinySam(), "sam_bad")
    si.save_traced(si.BadEncoder(), (torch.zeros(1, 3, 1024, 1024),),
                   os.path.join(out, "sam_bad_encoder", "image_encoder.pt"))
    export_fastsam.write_fastsam_folder(os.path.join(out, "fastsam_tiny"), "fastsam_tiny", 64,
                                        module=si.TinyYoloSeg(64))
    export_fastsam.write_fastsam_folder(os.path.join(out, "fastsam_bad"), "fastsam_bad", 64,
                                        module=si.TinyYoloSeg(64))
    si.save_traced(si.TinyYoloSeg(64, proto_size=8), (torch.zeros(1, 3, 64, 64),),
                   os.path.join(out, "fastsam_bad", "model.pt"))
    print(f"wrote SAM/FastSAM test models to {out}")


if __name__ == "__main__":
    main()
