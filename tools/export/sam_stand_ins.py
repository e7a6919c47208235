"""Stand-ins with segment_anything's and ultralytics' module signatures and
known, closed-form outputs (documented in make_sam_test_models.py), for
the exporters' tests and robohop's C++ tests."""
import torch

from robohop_export import trace

LOW_RES = 256
CELL = 64


class TinyImageEncoder(torch.nn.Module):
    """[1, 3, 1024, 1024] -> [1, 256, 64, 64] (16x16 average pooling, the 3
    channels repeated)."""

    def __init__(self, size=64):
        super().__init__()
        self.size = size

    def forward(self, x):
        pooled = torch.nn.functional.adaptive_avg_pool2d(x, self.size)
        return pooled.repeat(1, 86, 1, 1)[:, :256]


class TinyPromptEncoder(torch.nn.Module):
    """Sparse embedding [B, 2, 256] carrying the point in channels 0, 1 (and
    its label in 2); a padding token as SAM adds without a box."""

    def forward(self, points, boxes, masks):
        coords, labels = points
        b = coords.shape[0]
        first = torch.zeros(b, 1, 256)
        first[:, :, 0:2] = coords
        first[:, :, 2] = labels
        sparse = torch.cat([first, torch.zeros(b, 1, 256)], dim=1)
        dense = torch.zeros(1, 256, 64, 64).expand(b, -1, -1, -1)  # as SAM: no copy
        return sparse, dense

    def get_dense_pe(self):
        return torch.zeros(1, 256, 64, 64)


def _square(u, v, half, inside):
    """[B, 256, 256] logits: `inside` on the half-size square of the cell of
    (u, v), -10 elsewhere."""
    cu = torch.floor(u / CELL) * CELL + CELL // 2
    cv = torch.floor(v / CELL) * CELL + CELL // 2
    idx = torch.arange(LOW_RES, dtype=torch.float32)
    in_x = ((idx[None, :] >= (cu - half)[:, None]) & (idx[None, :] < (cu + half)[:, None])).float()
    in_y = ((idx[None, :] >= (cv - half)[:, None]) & (idx[None, :] < (cv + half)[:, None])).float()
    inside_mask = torch.bmm(in_y[:, :, None], in_x[:, None, :])  # [B, 256, 256] of 0/1
    return inside_mask * (inside + 10.0) - 10.0


class TinyMaskDecoder(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.multimask_asked = []

    def forward(self, image_embeddings, image_pe, sparse_prompt_embeddings,
                dense_prompt_embeddings, multimask_output):
        self.multimask_asked.append(multimask_output)
        u = sparse_prompt_embeddings[:, 0, 0] / 4
        v = sparse_prompt_embeddings[:, 0, 1] / 4
        zero = (image_embeddings[0, 0, 0, 0] + image_pe[0, 0, 0, 0]
                + dense_prompt_embeddings[0, 0, 0, 0]) * 0
        masks = torch.stack([_square(u, v, 16, 10.0), _square(u, v, 24, 10.0),
                             _square(u, v, 8, 0.5)], dim=1) + zero
        iou0 = 0.9 + 0.09 * torch.remainder(u, CELL) / CELL
        iou = torch.stack([iou0, torch.full_like(u, 0.5), torch.full_like(u, 0.99)], dim=1)
        # SAM's decoder returns 4 masks and slices [:, 1:] for multimask.
        if multimask_output:
            return masks, iou
        return masks[:, :1], iou[:, :1]


class TinySam(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.image_encoder = TinyImageEncoder()
        self.prompt_encoder = TinyPromptEncoder()
        self.mask_decoder = TinyMaskDecoder()


class BadDecoder(torch.nn.Module):
    def forward(self, image_embeddings, point_coords, point_labels):
        b = point_coords.shape[0]
        return torch.zeros(b, 2, LOW_RES, LOW_RES), torch.zeros(b, 2)


class BadEncoder(torch.nn.Module):
    def forward(self, x):
        return torch.zeros(1, 256, 32, 32) + x.mean() * 0


# FastSAM: anchors (cx, cy, w, h, score), all with coefficient 1 on proto 0.
ANCHORS = [(20, 30, 16, 16, 0.9), (21, 31, 16, 16, 0.8), (44, 40, 12, 20, 0.6),
           (40, 20, 8, 8, 0.3)]


class TinyYoloSeg(torch.nn.Module):
    """YOLOv8-seg export-mode output: (preds [1, 37, 4], protos [1, 32, S/4, S/4])."""

    def __init__(self, size, proto_size=None):
        super().__init__()
        preds = torch.zeros(1, 4 + 1 + 32, len(ANCHORS))
        for i, (cx, cy, w, h, s) in enumerate(ANCHORS):
            preds[0, 0:5, i] = torch.tensor([cx, cy, w, h, s], dtype=torch.float32)
            preds[0, 5, i] = 1.0
        p = proto_size or size // 4
        protos = torch.zeros(1, 32, p, p)
        protos[0, 0] = 10.0
        protos[0, 1] = -10.0
        self.register_buffer("preds", preds)
        self.register_buffer("protos", protos)

    def forward(self, x):
        zero = x.mean() * 0
        return self.preds + zero, self.protos + zero


def save_traced(module, example, path):
    trace(module, example).save(path)
