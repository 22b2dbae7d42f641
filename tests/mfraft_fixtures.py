"""Tiny patch datasets with exact flow truth for the MF-RAFT tests (written with dataset_format)."""

import numpy as np
import pytest

from riverflow.engine.patches import dataset_format


@pytest.fixture(autouse=True)
def one_thread(monkeypatch):
    """Tiny tensors on a shared 2-core machine: one thread is several times faster than two.
    Autouse in the modules that import it."""
    import torch

    monkeypatch.setenv("OMP_NUM_THREADS", "1")
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


def translating_texture(n_frames, size, dx, dy, seed=0, channels=1):
    """``n_frames`` frames of a blurred random texture translated by (dx, dy) px per frame, uint8."""
    import cv2

    rng = np.random.default_rng(seed)
    margin = int(np.ceil(n_frames * max(abs(dx), abs(dy)))) + 8
    canvas = size + 2 * margin
    base = rng.random((canvas, canvas, channels)).astype(np.float32)
    base = cv2.GaussianBlur(base, (0, 0), 1.2).reshape(canvas, canvas, channels)
    base = (base - base.min()) / (np.ptp(base) + 1e-9) * 255.0
    frames = []
    for k in range(n_frames):
        # content moves by +k*(dx, dy): frame_k(x) = base(x - k*d)
        m = np.float32([[1, 0, k * dx], [0, 1, k * dy]])
        moved = cv2.warpAffine(base, m, (canvas, canvas), flags=cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_REFLECT).reshape(canvas, canvas, channels)
        frames.append(moved[margin:margin + size, margin:margin + size])
    frames = np.clip(np.rint(np.stack(frames)), 0, 255).astype(np.uint8)
    return frames[..., 0] if channels == 1 else frames


def write_translation_dataset(folder, shifts, n_frames=4, size=64, channels=1, survey="test", seed=0,
                              valid_rows=None):
    """A patch dataset: one instance per (dx, dy) in ``shifts``; ``valid_rows`` limits the valid mask."""
    rows = []
    for i, (dx, dy) in enumerate(shifts):
        frames = translating_texture(n_frames, size, dx, dy, seed=seed + i, channels=channels)
        flow = np.stack([np.full((size, size), dx, np.float32), np.full((size, size), dy, np.float32)])
        valid = np.ones((size, size), np.uint8)
        if valid_rows is not None:
            valid[:] = 0
            valid[valid_rows] = 1
        rel = dataset_format.write_instance(folder, i, frames, flow, valid)
        rows.append({"id": i, "file": rel, "survey_id": survey, "resolution": 0.01, "stride": 5,
                     "rotation_deg": 0.0, "x": 100.0 + i, "y": 200.0, "valid_fraction": float(valid.mean()),
                     "fps": 30.0, "dt": 5 / 30.0})
    dataset_format.write_index(folder, rows)
    dataset_format.write_dataset_json(folder, sequence_length=n_frames, patch_size=size, channels=channels,
                                      count=len(rows), surveys=[survey], created_by="tests/mfraft_fixtures.py")
    return str(folder)


#: a very small MF-RAFT (about 40 k parameters) so that training tests take seconds on a shared CPU;
#: the mechanics (loss, optimiser, checkpoints, torchrun) are those of every configuration
TINY_CONFIG = {
    "in_channels": 3, "feature_layers": [8, 8, 16, 24], "feature_dim": 24, "feature_block": "residual",
    "context_layers": [8, 8, 16, 24], "context_norm": "none", "context_block": "residual",
    "hidden_dim": 16, "context_dim": 16, "fuse_kernel": 3, "corr_levels": 2, "corr_radius": 2,
    "motion": {"corr_layers": [32], "flow_layers": [16, 8], "out_dim": 24}, "update_gru": "plain",
    "head_dim": 32, "mask_dim": 16, "dropout": 0.0,
}
