"""Small stand-ins with the official models' method signatures, for tests of
the exporters and of robohop's C++ model code (deterministic outputs that a
test can compute independently)."""
import torch


def _patch_features(x, patch):
    """[B, 3, H, W] -> [B, G, 5]: patch-mean RGB, patch row, patch column."""
    b, _, h, w = x.shape
    rgb = torch.nn.functional.avg_pool2d(x, patch)  # [B, 3, gh, gw]
    gh, gw = rgb.shape[2], rgb.shape[3]
    rows = torch.arange(gh, dtype=x.dtype).view(1, 1, gh, 1).expand(b, 1, gh, gw)
    cols = torch.arange(gw, dtype=x.dtype).view(1, 1, 1, gw).expand(b, 1, gh, gw)
    f = torch.cat([rgb, rows, cols], dim=1)
    return f.flatten(2).transpose(1, 2)


class TinyDinoV2(torch.nn.Module):
    """dinov2 DinoVisionTransformer stand-in: blocks, get_intermediate_layers."""

    def __init__(self, patch=14, depth=2):
        super().__init__()
        self.patch_size = patch
        self.blocks = torch.nn.ModuleList([torch.nn.Identity() for _ in range(depth)])

    def get_intermediate_layers(self, x, n=1, reshape=False, return_class_token=False, norm=True):
        indices = list(range(len(self.blocks) - n, len(self.blocks))) if isinstance(n, int) else n
        return tuple(_patch_features(x, self.patch_size) for _ in indices)


class TinyDinoV1(torch.nn.Module):
    """dino VisionTransformer stand-in: outputs CLS + patch tokens."""

    def __init__(self, patch=16, depth=2):
        super().__init__()
        self.patch_size = patch
        self.blocks = torch.nn.ModuleList([torch.nn.Identity() for _ in range(depth)])

    def get_intermediate_layers(self, x, n=1):
        f = _patch_features(x, self.patch_size)
        cls = torch.full((f.shape[0], 1, f.shape[2]), 100.0)
        return [torch.cat([cls, f], dim=1) for _ in range(n)]


class TinyClip(torch.nn.Module):
    """CLIP model stand-in: encode_image = mean normalized RGB; encode_text =
    sum of table rows of the tokens."""

    def __init__(self, table):
        super().__init__()
        self.register_buffer("table", table)

    def encode_image(self, x):
        return x.mean(dim=(2, 3))

    def encode_text(self, tokens):
        return self.table[tokens].sum(dim=1)
