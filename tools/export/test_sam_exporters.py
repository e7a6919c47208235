"""Tests of export_sam.py / export_fastsam.py on stand-in modules (run by
CTest as models_sam_export_python_test:
/usr/bin/python3 test_sam_exporters.py; exit 77 when torch is absent)."""
import json
import os
import tempfile
import unittest


from torch_or_skip import require_torch

require_torch(as_script=__name__ == "__main__")
import torch  # noqa: E402

import export_fastsam
import export_sam
import sam_stand_ins as si


class TwoMaskDecoder(si.TinyMaskDecoder):
    def forward(self, *args, **kwargs):
        masks, iou = super().forward(*args, **kwargs)
        return masks[:, :2], iou[:, :2]


class SamExporterTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = os.path.join(self.tmp.name, "sam")

    def tearDown(self):
        self.tmp.cleanup()

    def test_folder_layout_and_known_outputs(self):
        sam = si.TinySam()
        m = export_sam.write_sam_folder(self.dir, sam, "sam_tiny")
        self.assertEqual(m["kind"], "sam")
        self.assertEqual(m["input_size"], [1024, 1024])
        self.assertEqual(m["pixel_mean"], [123.675, 116.28, 103.53])
        self.assertEqual(m["pixel_std"], [58.395, 57.12, 57.375])
        self.assertEqual(m["files"], {"image_encoder": "image_encoder.pt",
                                      "prompt_decoder": "prompt_decoder.pt"})
        with open(os.path.join(self.dir, "model.json")) as f:
            self.assertEqual(json.load(f)["outputs"]["prompt_decoder"]["outputs"]["low_res_masks"],
                             ["B", 3, 256, 256])
        self.assertTrue(sam.mask_decoder.multimask_asked)
        self.assertTrue(all(sam.mask_decoder.multimask_asked))
        dec = torch.jit.load(os.path.join(self.dir, "prompt_decoder.pt"))
        coords = torch.tensor([[[200.0, 100.0]], [[700.0, 900.0]], [[10.0, 10.0]]])
        masks, iou = dec(torch.zeros(1, 256, 64, 64), coords, torch.ones(3, 1))
        self.assertEqual(list(masks.shape), [3, 3, 256, 256])
        # point 0: u = 50, v = 25 -> cell centre (32, 32), square [16, 48).
        self.assertEqual(float(masks[0, 0, 16, 16]), 10.0)
        self.assertEqual(float(masks[0, 0, 47, 47]), 10.0)
        self.assertEqual(float(masks[0, 0, 48, 30]), -10.0)
        self.assertAlmostEqual(float(iou[0, 0]), 0.9 + 0.09 * 50 / 64, places=6)
        # point 1: u = 175, v = 225 -> centre (160, 224).
        self.assertEqual(float(masks[1, 0, 224, 160]), 10.0)
        self.assertEqual(float(masks[1, 2, 224, 160]), 0.5)
        self.assertAlmostEqual(float(iou[1, 1]), 0.5, places=6)

    def test_refuses_non_empty_folder(self):
        export_sam.write_sam_folder(self.dir, si.TinySam(), "a")
        with self.assertRaises(SystemExit):
            export_sam.write_sam_folder(self.dir, si.TinySam(), "b")
        export_sam.write_sam_folder(self.dir, si.TinySam(), "b", overwrite=True)

    def test_self_check_rejects_wrong_layout(self):
        sam = si.TinySam()
        sam.mask_decoder = TwoMaskDecoder()
        with self.assertRaises(SystemExit) as e:
            export_sam.write_sam_folder(self.dir, sam, "bad")
        self.assertIn("prompt_decoder masks", str(e.exception))

    def test_fixed_batch(self):
        m = export_sam.write_sam_folder(self.dir, si.TinySam(), "fixed", fixed_batch=4)
        self.assertEqual(m["decoder_batch"], 4)


class FastSamExporterTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = os.path.join(self.tmp.name, "fastsam")

    def tearDown(self):
        self.tmp.cleanup()

    def test_traced_module(self):
        m = export_fastsam.write_fastsam_folder(self.dir, "tiny", 64, module=si.TinyYoloSeg(64))
        self.assertEqual(m["kind"], "fastsam")
        self.assertEqual(m["input_size"], [64, 64])
        self.assertEqual(m["pixel_std"], [255.0, 255.0, 255.0])
        self.assertEqual(m["outputs"]["model"]["preds"], [1, 37, 4])
        self.assertEqual(m["outputs"]["model"]["protos"], [1, 32, 16, 16])

    def test_copied_torchscript_and_checks(self):
        src = os.path.join(self.tmp.name, "exported.torchscript")
        si.save_traced(si.TinyYoloSeg(64), (torch.zeros(1, 3, 64, 64),), src)
        m = export_fastsam.write_fastsam_folder(self.dir, "copied", 64, torchscript_path=src)
        self.assertEqual(m["files"], {"model": "model.pt"})
        with self.assertRaises(SystemExit):
            export_fastsam.write_fastsam_folder(self.dir + "2", "x", 60, torchscript_path=src)
        bad = os.path.join(self.tmp.name, "bad.torchscript")
        si.save_traced(si.TinyYoloSeg(64, proto_size=8), (torch.zeros(1, 3, 64, 64),), bad)
        with self.assertRaises(SystemExit) as e:
            export_fastsam.write_fastsam_folder(self.dir + "3", "x", 64, torchscript_path=bad)
        self.assertIn("protos", str(e.exception))


if __name__ == "__main__":
    unittest.main(verbosity=2)
