"""Tests of the exporters' own logic on stand-in modules (run by CTest as
models_export_python_test: /usr/bin/python3 test_exporters.py; exit 77 when torch is absent)."""
import gzip
import json
import os
import tempfile
import unittest

import subprocess
import sys

from torch_or_skip import require_torch

require_torch(as_script=__name__ == "__main__")
import torch  # noqa: E402

import make_test_models
import robohop_export as rx
import stand_ins

HERE = os.path.dirname(os.path.abspath(__file__))


class RecordingDinoV2(stand_ins.TinyDinoV2):
    def __init__(self):
        super().__init__(14, depth=4)
        self.asked = None

    def get_intermediate_layers(self, x, n=1, reshape=False, return_class_token=False, norm=True):
        self.asked = (n, reshape)
        return super().get_intermediate_layers(x, n, reshape)


class WrongShape(torch.nn.Module):
    def forward(self, x):
        return x.mean(dim=(2, 3))  # [B, 3], not patch tokens


class ExporterTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_dinov2_wrapper_asks_the_chosen_block_without_reshape(self):
        backbone = RecordingDinoV2()
        w = rx.DinoV2Patches(backbone, layer=-2)
        self.assertEqual(w.layer, 2)
        out = w(torch.zeros(1, 3, 28, 42))
        self.assertEqual(backbone.asked, ([2], False))
        self.assertEqual(list(out.shape), [1, 6, 5])

    def test_dino_v1_wrapper_drops_cls_and_counts_blocks_from_the_end(self):
        w = rx.DinoV1Patches(stand_ins.TinyDinoV1(16, depth=12), layer=8)
        self.assertEqual(w.n_last, 4)
        out = w(torch.zeros(1, 3, 32, 48))
        self.assertEqual(list(out.shape), [1, 6, 5])
        self.assertLess(float(out.abs().max()), 100.0)  # the CLS stand-in is 100

    def test_vit_folder_manifest_and_reload(self):
        out = os.path.join(self.dir, "d")
        m = rx.export_vit_patches(out, "dinov2", "t", rx.DinoV2Patches(stand_ins.TinyDinoV2()), (28, 42),
                                  14, 5, layer=1)
        with open(os.path.join(out, "model.json")) as f:
            on_disk = json.load(f)
        self.assertEqual(on_disk, m)
        self.assertEqual(on_disk["format"], "robohop-model")
        self.assertEqual(on_disk["files"], {"model": "model.pt"})
        loaded = torch.jit.load(os.path.join(out, "model.pt"))
        x = torch.rand(3, 3, 28, 42)
        self.assertTrue(torch.allclose(loaded(x), stand_ins._patch_features(x, 14)))

    def test_input_size_must_be_a_multiple_of_the_patch(self):
        with self.assertRaises(SystemExit):
            rx.export_vit_patches(os.path.join(self.dir, "d"), "dinov2", "t",
                                  rx.DinoV2Patches(stand_ins.TinyDinoV2()), (30, 42), 14, 5, layer=1)

    def test_self_check_refuses_a_wrong_output_shape(self):
        with self.assertRaises(SystemExit) as e:
            rx.export_vit_patches(os.path.join(self.dir, "d"), "dinov2", "t", WrongShape(), (28, 28), 14, 5,
                                  layer=0)
        self.assertIn("self-check failed", str(e.exception))

    def test_refuses_a_non_empty_folder_without_overwrite(self):
        out = os.path.join(self.dir, "d")
        os.makedirs(out)
        open(os.path.join(out, "x"), "w").close()
        with self.assertRaises(SystemExit):
            rx.export_vit_patches(out, "dinov2", "t", rx.DinoV2Patches(stand_ins.TinyDinoV2()), (28, 28), 14, 5,
                                  layer=0)

    def test_clip_folder_has_both_encoders_and_the_vocab(self):
        vocab = os.path.join(self.dir, "bpe.txt.gz")
        with gzip.open(vocab, "wt") as f:
            f.write("#v\n")
        table = torch.randn(49408, 3)
        out = os.path.join(self.dir, "c")
        m = rx.export_clip(out, "t", stand_ins.TinyClip(table), 16, 3, vocab)
        self.assertEqual(sorted(m["files"]), ["image_encoder", "text_encoder", "vocab"])
        self.assertTrue(os.path.isfile(os.path.join(out, "bpe.txt.gz")))
        text = torch.jit.load(os.path.join(out, "text_encoder.pt"))
        tokens = torch.zeros(3, 77, dtype=torch.long)
        tokens[:, 0], tokens[:, 1], tokens[:, 2] = 49406, 7, 49407
        self.assertTrue(torch.allclose(text(tokens), table[tokens].sum(1)))

    def test_synthetic_vocab_gives_one_token_per_word(self):
        path = os.path.join(self.dir, "v.txt.gz")
        ids = make_test_models.synthetic_vocab(path)
        with gzip.open(path, "rt") as f:
            lines = f.read().split("\n")[1:]
        ranks = {tuple(l.split(" ")): i for i, l in enumerate(lines[:make_test_models.NUM_MERGES])}
        for word, token in ids.items():
            toks = make_test_models.bpe(list(word[:-1]) + [word[-1] + "</w>"], ranks)
            self.assertEqual(toks, [word + "</w>"])
            a, b = lines[token - 512].split(" ")
            self.assertEqual(a + b, word + "</w>")
        self.assertEqual(len(set(ids.values())), len(ids))


# A torch.hub repository of stand-ins with the official hubconf entry points
# (dinov2_vits14, dino_vits16): weights of their own (a projection of each
# patch's mean colour), and an entry that refuses pretrained=True, which
# would download the official weights.
HUBCONF = """
import torch

dependencies = ["torch"]


class _Vit(torch.nn.Module):
    def __init__(self, patch, cls):
        super().__init__()
        self.patch_size = patch
        self.cls = cls
        self.blocks = torch.nn.ModuleList([torch.nn.Identity() for _ in range(2)])
        self.proj = torch.nn.Linear(3, 384)

    def _tokens(self, x):
        t = self.proj(torch.nn.functional.avg_pool2d(x, self.patch_size).flatten(2).transpose(1, 2))
        return torch.cat([torch.zeros_like(t[:, :1]), t], 1) if self.cls else t

    def get_intermediate_layers(self, x, n=1, reshape=False, return_class_token=False, norm=True):
        k = n if isinstance(n, int) else len(n)
        return tuple(self._tokens(x) for _ in range(k)) if not self.cls else [self._tokens(x)] * k


def _make(patch, cls, pretrained):
    if pretrained:
        raise RuntimeError("pretrained=True: this would download the official weights")
    return _Vit(patch, cls)


def dinov2_vits14(pretrained=True, **kwargs):
    return _make(14, False, pretrained)


def dino_vits16(pretrained=True, **kwargs):
    return _make(16, True, pretrained)
"""


class CheckpointExportTest(unittest.TestCase):
    """export_dinov2.py / export_dino.py --checkpoint: a local state_dict, offline (issue 31)."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        self.repo = os.path.join(self.dir, "repo")
        os.makedirs(self.repo)
        with open(os.path.join(self.repo, "hubconf.py"), "w") as f:
            f.write(HUBCONF)

    def tearDown(self):
        self.tmp.cleanup()

    def run_exporter(self, script, *args):
        # TORCH_HOME in the temp folder: no torch.hub cache to fall back on.
        env = dict(os.environ, TORCH_HOME=os.path.join(self.dir, "torch_home"), PYTHONDONTWRITEBYTECODE="1")
        return subprocess.run([sys.executable, script, "--repo", self.repo, *args], cwd=HERE, env=env,
                              capture_output=True, text=True, timeout=600)

    def checkpoint(self, name, wrap=None, extra=None):
        g = torch.Generator().manual_seed(7)
        state = {"proj.weight": torch.randn(384, 3, generator=g), "proj.bias": torch.randn(384, generator=g)}
        state.update(extra or {})
        path = os.path.join(self.dir, name)
        torch.save(wrap(state) if wrap else state, path)
        return path, state

    def check_export(self, script, model, patch, input_size, wrap=None):
        path, state = self.checkpoint(model + ".pth", wrap)
        out = os.path.join(self.dir, model)
        r = self.run_exporter(script, "--model", model, "--checkpoint", path, "--input-size",
                              *map(str, input_size), "-o", out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        with open(os.path.join(out, "model.json")) as f:
            manifest = json.load(f)
        self.assertEqual(manifest["checkpoint"], model + ".pth")
        self.assertEqual(manifest["feature_dim"], 384)
        exported = torch.jit.load(os.path.join(out, "model.pt"))
        x = torch.rand(1, 3, *input_size, generator=torch.Generator().manual_seed(3))
        expected = torch.nn.functional.avg_pool2d(x, patch).flatten(2).transpose(1, 2) @ state["proj.weight"].T
        expected = expected + state["proj.bias"]
        self.assertTrue(torch.allclose(exported(x), expected, atol=1e-5), "the checkpoint's weights were not used")

    def test_dinov2_exports_from_a_local_state_dict(self):
        self.check_export("export_dinov2.py", "dinov2_vits14", 14, (28, 42))

    def test_dino_exports_from_a_local_state_dict(self):
        self.check_export("export_dino.py", "dino_vits16", 16, (32, 48))

    def test_dino_takes_the_teacher_backbone_of_a_training_checkpoint(self):
        def teacher(state):
            t = {"backbone." + k: v for k, v in state.items()}
            t["head.last_layer.weight"] = torch.zeros(2, 2)  # the DINO head: not the backbone's
            return {"teacher": t, "epoch": 100}
        self.check_export("export_dino.py", "dino_vits16", 16, (32, 48), wrap=teacher)

    def test_without_checkpoint_the_hub_weights_are_asked_for(self):
        r = self.run_exporter("export_dinov2.py", "-o", os.path.join(self.dir, "o"), "--input-size", "28", "42")
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("would download the official weights", r.stderr)

    def test_a_checkpoint_of_another_model_is_refused_naming_the_file_and_keys(self):
        path, _ = self.checkpoint("other.pth", extra={"head.weight": torch.zeros(1)})
        del_path, _ = self.checkpoint("bad.pth", wrap=lambda s: {"proj.weight": s["proj.weight"]})
        for ck, words in ((path, ["does not fit dinov2_vits14", "unexpected head.weight"]),
                          (del_path, ["does not fit dinov2_vits14", "missing proj.bias"]),
                          (os.path.join(self.dir, "none.pth"), ["no such file"])):
            r = self.run_exporter("export_dinov2.py", "--checkpoint", ck, "--input-size", "28", "42",
                                  "-o", os.path.join(self.dir, "o"))
            self.assertEqual(r.returncode, 1, r.stderr)
            self.assertIn("--checkpoint " + ck + ":", r.stderr)
            for w in words:
                self.assertIn(w, r.stderr)
            self.assertFalse(os.path.exists(os.path.join(self.dir, "o", "model.json")))
        with open(os.path.join(self.dir, "text.pth"), "w") as f:
            f.write("not a checkpoint")
        r = self.run_exporter("export_dinov2.py", "--checkpoint", os.path.join(self.dir, "text.pth"),
                              "-o", os.path.join(self.dir, "o"))
        self.assertEqual(r.returncode, 1)
        self.assertIn("not a torch checkpoint", r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
