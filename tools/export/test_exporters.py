"""Tests of the exporters' own logic on stand-in modules (run by CTest as
models_export_python_test: /usr/bin/python3 test_exporters.py; exit 77 when torch is absent)."""
import gzip
import json
import os
import tempfile
import unittest

import importlib.util
import sys

# CTest runs this file as a script: exit 77 (its SKIP_RETURN_CODE) exactly
# when this python has no torch at all; a torch that is there but fails to
# import is a failure, like any failing test (unittest.main exits 1).
if importlib.util.find_spec("torch") is None:  # pragma: no cover
    reason = f"SKIPPED: {sys.executable} has no torch (install python3-torch)"
    if __name__ == "__main__":
        print(reason)
        sys.exit(77)
    raise unittest.SkipTest(reason)
import torch  # noqa: E402

import make_test_models
import robohop_export as rx
import stand_ins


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


if __name__ == "__main__":
    unittest.main(verbosity=2)
