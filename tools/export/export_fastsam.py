#!/usr/bin/env python3
"""Export FastSAM (CASIA-IVA-Lab/FastSAM, a YOLOv8-seg model) as a robohop
"fastsam" model folder.

  pip install ultralytics
  python3 export_fastsam.py --weights FastSAM-s.pt --imgsz 640 -o models/fastsam_s
  python3 export_fastsam.py --weights FastSAM-x.pt --imgsz 1024 -o models/fastsam_x

This runs ultralytics' own TorchScript export,
YOLO(weights).export(format="torchscript", imgsz=S), and copies the file
(or, with --trace, torch.jit.trace of the loaded model in export mode).
The folder holds
  model.pt    [1, 3, S, S] RGB in 0..1, letterboxed (padding colour 114)
              -> (preds [1, 4 + nc + 32, N]: cx, cy, w, h (input pixels),
                  class scores, mask coefficients;
                  protos [1, 32, S/4, S/4])
  model.json
"""
import argparse
import json
import os
import shutil

import torch

from robohop_export import FORMAT, VERSION


def _outputs(out):
    """(preds, protos) from a YOLOv8-seg forward: export mode gives
    (preds, protos); training-style output gives (preds, (x, mc, protos))."""
    if not isinstance(out, (tuple, list)) or len(out) != 2:
        raise SystemExit("self-check failed: model does not return (preds, protos)")
    preds, protos = out
    if isinstance(protos, (tuple, list)):
        protos = protos[-1]
    return preds, protos


def check_fastsam_file(path, image_size, num_classes=1, num_masks=32):
    """Loads a TorchScript YOLOv8-seg file and checks its I/O on a probe."""
    m = torch.jit.load(path, map_location="cpu").eval()
    with torch.no_grad():
        preds, protos = _outputs(m(torch.rand(1, 3, image_size, image_size)))
    s4 = image_size // 4
    if preds.dim() != 3 or preds.shape[0] != 1 or preds.shape[1] != 4 + num_classes + num_masks:
        raise SystemExit(f"self-check failed: preds has shape {list(preds.shape)}, expected "
                         f"[1, {4 + num_classes + num_masks}, N]")
    if list(protos.shape) != [1, num_masks, s4, s4]:
        raise SystemExit(f"self-check failed: protos has shape {list(protos.shape)}, expected "
                         f"[1, {num_masks}, {s4}, {s4}]")
    return int(preds.shape[2])


def write_fastsam_folder(out_dir, name, image_size, torchscript_path=None, module=None,
                         num_classes=1, overwrite=False, extra=None):
    """Writes model.pt (copied from torchscript_path, or traced from
    `module`), checks it and writes model.json. Returns the manifest."""
    if image_size % 32:
        raise SystemExit(f"--imgsz {image_size} must be a multiple of 32")
    if os.path.exists(out_dir) and os.listdir(out_dir) and not overwrite:
        raise SystemExit(f"{out_dir} exists and is not empty (pass --overwrite)")
    os.makedirs(out_dir, exist_ok=True)
    target = os.path.join(out_dir, "model.pt")
    if torchscript_path is not None:
        shutil.copyfile(torchscript_path, target)
    else:
        with torch.no_grad():
            traced = torch.jit.trace(module.eval(), torch.rand(1, 3, image_size, image_size),
                                     check_trace=False, strict=False)
        traced.save(target)
    n = check_fastsam_file(target, image_size, num_classes)
    manifest = {
        "format": FORMAT, "version": VERSION, "kind": "fastsam", "name": name,
        "files": {"model": "model.pt"},
        "input_size": [image_size, image_size],
        "pixel_mean": [0.0, 0.0, 0.0], "pixel_std": [255.0, 255.0, 255.0],
        "num_classes": num_classes, "num_masks": 32,
        "outputs": {"model": {"input": [1, 3, image_size, image_size],
                              "preds": [1, 4 + num_classes + 32, n],
                              "protos": [1, 32, image_size // 4, image_size // 4],
                              "note": "RGB 0..1 letterboxed (colour 114, centred); preds rows "
                                      "cx, cy, w, h in input pixels, class scores, mask "
                                      "coefficients"}},
    }
    manifest.update(extra or {})
    with open(os.path.join(out_dir, "model.json"), "w") as f:
        json.dump(manifest, f, indent=2)
    return manifest


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--weights", required=True, help="FastSAM-s.pt or FastSAM-x.pt")
    p.add_argument("--imgsz", type=int, default=640, help="network input S (multiple of 32)")
    p.add_argument("--trace", action="store_true",
                   help="torch.jit.trace the model instead of ultralytics' exporter")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--overwrite", action="store_true")
    a = p.parse_args()
    from ultralytics import YOLO  # the user's install
    name = os.path.splitext(os.path.basename(a.weights))[0]
    yolo = YOLO(a.weights)
    if a.trace:
        model = yolo.model.eval().float()
        for m in model.modules():  # the heads' export mode returns (preds, protos)
            if hasattr(m, "export"):
                m.export = True
        man = write_fastsam_folder(a.output, name, a.imgsz, module=model, overwrite=a.overwrite)
    else:
        path = yolo.export(format="torchscript", imgsz=a.imgsz)
        man = write_fastsam_folder(a.output, name, a.imgsz, torchscript_path=str(path),
                                   overwrite=a.overwrite)
    print(f"wrote {a.output}: {man['name']} at {a.imgsz}")


if __name__ == "__main__":
    main()
