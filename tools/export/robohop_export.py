"""Shared logic of the robohop model exporters (tools/export/export_*.py).

A robohop model folder is `model.json` (the manifest, see
src/robohop/models/model_folder.h and docs/MODELS.md) beside TorchScript
files. This module holds the wrapper nn.Modules that give each model family
the inputs/outputs robohop's C++ side expects, and `write_model_folder`,
which traces them, saves them, reloads the files and checks their output
shapes on probe inputs (batch sizes 1 and 2) before writing model.json.

The wrappers only rely on the public methods of the official model code:
  DINOv2  backbone.get_intermediate_layers(x, n=[i], reshape=False)
          -> patch tokens without CLS/register tokens, [B, Gh*Gw, D]
  DINO v1 backbone.get_intermediate_layers(x, n=k) -> [B, 1+Gh*Gw, D]
  CLIP    model.encode_image(x) -> [B, D]; model.encode_text(tokens) -> [B, D]
so the tests run them on small stand-in modules with the same signatures.
"""
import json
import os
import shutil

import torch

FORMAT = "robohop-model"
VERSION = 1

# Pixel statistics on the 0..255 RGB scale.
IMAGENET_MEAN = [0.485 * 255, 0.456 * 255, 0.406 * 255]
IMAGENET_STD = [0.229 * 255, 0.224 * 255, 0.225 * 255]
CLIP_MEAN = [0.48145466 * 255, 0.4578275 * 255, 0.40821073 * 255]
CLIP_STD = [0.26862954 * 255, 0.26130258 * 255, 0.27577711 * 255]
CLIP_CONTEXT = 77


class DinoV2Patches(torch.nn.Module):
    """DINOv2 (facebookresearch/dinov2): patch tokens of block `layer`
    (0-based; -1 = last), layer-normed, CLS and register tokens dropped.
    Input [B, 3, H, W] normalized; output [B, (H/p)*(W/p), D]."""

    def __init__(self, backbone, layer=-1):
        super().__init__()
        depth = len(backbone.blocks)
        self.layer = layer % depth
        self.backbone = backbone

    def forward(self, x):
        return self.backbone.get_intermediate_layers(x, n=[self.layer], reshape=False)[0]


class DinoV1Patches(torch.nn.Module):
    """DINO v1 (facebookresearch/dino): patch tokens of block `layer`
    (0-based; -1 = last), layer-normed, CLS dropped. Same I/O as DinoV2Patches."""

    def __init__(self, backbone, layer=-1):
        super().__init__()
        depth = len(backbone.blocks)
        self.layer = layer % depth
        self.n_last = depth - self.layer
        self.backbone = backbone

    def forward(self, x):
        return self.backbone.get_intermediate_layers(x, n=self.n_last)[0][:, 1:, :]


class ClipImage(torch.nn.Module):
    """CLIP image encoder: [B, 3, S, S] normalized -> [B, D] float32, not
    normalized (robohop l2-normalizes). Keeps only `model.visual` when the
    model has one (OpenAI clip and open_clip: encode_image(x) is
    visual(x)), so the file holds the image tower alone."""

    def __init__(self, model):
        super().__init__()
        self.visual = getattr(model, "visual", None)
        self.model = None if self.visual is not None else model

    def forward(self, x):
        if self.visual is not None:
            return self.visual(x).float()
        return self.model.encode_image(x).float()


class ClipText(torch.nn.Module):
    """CLIP text encoder: int64 token ids [B, 77] (start, BPE ids, end, zero
    padding; CLIP's tokenize) -> [B, D] float32, not normalized."""

    def __init__(self, model):
        super().__init__()
        self.model = model

    def forward(self, tokens):
        return self.model.encode_text(tokens).float()


def vit_probe(input_size):
    h, w = input_size
    return [torch.randn(1, 3, h, w), torch.randn(2, 3, h, w)]


def token_probe():
    probes = []
    for batch in (1, 2):
        t = torch.zeros(batch, CLIP_CONTEXT, dtype=torch.long)
        t[:, 0] = 49406
        t[:, 1] = 320
        t[:, 2] = 49407
        probes.append(t)
    return probes


def trace(module, example):
    module = module.eval()
    with torch.no_grad():
        return torch.jit.trace(module, example, check_trace=False)


def _expected(shape, batch):
    return [batch if s == "B" else s for s in shape]


def write_model_folder(out_dir, manifest, modules, copies=None, overwrite=False):
    """Traces modules {role: (module, [probe_b1, probe_b2], out_shape)} where
    out_shape uses "B" for the batch, saves them as <role>.pt, copies files
    {role: source path}, self-checks the saved files and writes model.json.
    Returns the manifest written."""
    if os.path.exists(out_dir) and os.listdir(out_dir) and not overwrite:
        raise SystemExit(f"{out_dir} exists and is not empty (pass --overwrite)")
    os.makedirs(out_dir, exist_ok=True)
    files = {}
    for role, (module, probes, out_shape) in modules.items():
        path = os.path.join(out_dir, role + ".pt")
        traced = trace(module, probes[0])
        traced.save(path)
        loaded = torch.jit.load(path)
        with torch.no_grad():
            for probe in probes:
                got = list(loaded(probe).shape)
                want = _expected(out_shape, probe.shape[0])
                if got != want:
                    raise SystemExit(f"self-check failed: {role} gives {got} on {list(probe.shape)}, "
                                     f"expected {want}")
                ref = module(probe)
                if not torch.allclose(loaded(probe), ref, atol=1e-4, rtol=1e-3):
                    raise SystemExit(f"self-check failed: saved {role} differs from the eager module")
        files[role] = role + ".pt"
    for role, source in (copies or {}).items():
        name = os.path.basename(source)
        shutil.copyfile(source, os.path.join(out_dir, name))
        files[role] = name
    full = {"format": FORMAT, "version": VERSION}
    full.update(manifest)
    full["files"] = files
    with open(os.path.join(out_dir, "model.json"), "w") as f:
        json.dump(full, f, indent=2)
    return full


def load_checkpoint(module, path, what):
    """Loads the local state_dict `path` (a .pth file) into `module`, offline.

    Takes a plain state_dict (the official dinov2_*_pretrain.pth and
    dino_*_pretrain.pth files) or a training checkpoint holding one under
    "teacher" (DINO: its "backbone." weights), "model" or "state_dict"; a
    "module." or "backbone." prefix on every key is dropped. Every weight of
    `module` must be there and nothing else (SystemExit naming the file, the
    model `what` and up to five keys otherwise)."""
    if not os.path.isfile(path):
        raise SystemExit(f"--checkpoint {path}: no such file")
    try:
        state = torch.load(path, map_location="cpu")
    except Exception as e:  # pickle, zip or torch errors alike
        raise SystemExit(f"--checkpoint {path}: not a torch checkpoint ({type(e).__name__}: {e})")
    for key in ("teacher", "model", "state_dict"):
        if isinstance(state, dict) and isinstance(state.get(key), dict):
            state = state[key]
            if key == "teacher":
                state = {k: v for k, v in state.items() if k.startswith(("backbone.", "module.backbone."))}
            break
    if not isinstance(state, dict) or not all(torch.is_tensor(v) for v in state.values()):
        raise SystemExit(f"--checkpoint {path}: holds no state_dict of tensors")
    for prefix in ("module.", "backbone."):
        if state and all(k.startswith(prefix) for k in state):
            state = {k[len(prefix):]: v for k, v in state.items()}
    missing, unexpected = module.load_state_dict(state, strict=False)
    if missing or unexpected:
        def few(keys):
            return ", ".join(keys[:5]) + (f" (+{len(keys) - 5} more)" if len(keys) > 5 else "")
        raise SystemExit(f"--checkpoint {path}: does not fit {what}" +
                         (f"; missing {few(missing)}" if missing else "") +
                         (f"; unexpected {few(unexpected)}" if unexpected else ""))
    return module


def load_backbone(hub_repo, repo, model, checkpoint):
    """The torch.hub model `model`: from the local clone `repo` if given,
    else from `hub_repo` on GitHub (or torch.hub's cache); with
    `checkpoint`, built without weights (pretrained=False: nothing is
    downloaded) and loaded from that local state_dict."""
    kwargs = {"pretrained": False} if checkpoint else {}
    if repo:
        backbone = torch.hub.load(repo, model, source="local", **kwargs)
    else:
        backbone = torch.hub.load(hub_repo, model, **kwargs)
    if checkpoint:
        load_checkpoint(backbone, checkpoint, model)
    return backbone.eval()


def export_vit_patches(out_dir, kind, name, wrapper, input_size, patch_size, feature_dim, layer,
                       mean=IMAGENET_MEAN, std=IMAGENET_STD, overwrite=False, extra=None):
    """Writes a dinov2/dino folder for a patch-token wrapper."""
    h, w = input_size
    if h % patch_size or w % patch_size:
        raise SystemExit(f"--input-size {h} {w} must be a multiple of the patch size {patch_size}")
    grid = (h // patch_size) * (w // patch_size)
    manifest = {
        "kind": kind, "name": name, "input_size": [h, w], "pixel_mean": list(mean),
        "pixel_std": list(std), "feature_dim": feature_dim, "patch_size": patch_size,
        "layer": layer,
        "outputs": {"model": f"patch tokens [B, {h // patch_size}*{w // patch_size}, {feature_dim}], "
                             "row-major patch grid, no CLS/register tokens"},
    }
    manifest.update(extra or {})
    return write_model_folder(out_dir, manifest,
                              {"model": (wrapper, vit_probe(input_size), ["B", grid, feature_dim])},
                              overwrite=overwrite)


def export_clip(out_dir, name, model, image_size, feature_dim, vocab_path, mean=CLIP_MEAN,
                std=CLIP_STD, overwrite=False, extra=None):
    """Writes a clip folder: image_encoder.pt, text_encoder.pt and the BPE vocab."""
    if not os.path.isfile(vocab_path):
        raise SystemExit(f"vocab file {vocab_path} not found")
    manifest = {
        "kind": "clip", "name": name, "input_size": [image_size, image_size],
        "pixel_mean": list(mean), "pixel_std": list(std), "feature_dim": feature_dim,
        "context_length": CLIP_CONTEXT,
        "outputs": {"image_encoder": f"[B, {feature_dim}] image embedding, not normalized",
                    "text_encoder": f"int64 tokens [B, {CLIP_CONTEXT}] -> [B, {feature_dim}], "
                                    "not normalized"},
    }
    manifest.update(extra or {})
    modules = {
        "image_encoder": (ClipImage(model), vit_probe((image_size, image_size)), ["B", feature_dim]),
        "text_encoder": (ClipText(model), token_probe(), ["B", feature_dim]),
    }
    return write_model_folder(out_dir, manifest, modules, copies={"vocab": vocab_path},
                              overwrite=overwrite)
