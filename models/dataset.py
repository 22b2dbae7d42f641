"""Streaming torch Dataset over patch datasets (engine/patches/dataset_format.py).

One ``.npz`` instance is read per item, so a dataset never has to fit in
memory. Items are dicts of tensors:

* ``frames`` float32 (N, C, P, P) in 0..255,
* ``flow``   float32 (2, P, P) [dx, dy] px per step,
* ``valid``  float32 (P, P).

Domain randomisation (issue 5: "the weights learn motion, not our renderer's
look"), when ``augment`` is on, drawn per item from a generator seeded by
(seed, epoch, index) so that runs and resumed runs see the same data:

* geometry: the 8 flips / quarter turns of the square, applied to the
  imagery AND the vectors (the Eq. 5 rule: rotating pixels alone would break
  the physics), and time reversal (frames reversed, flow negated; valid for
  the stationary surface flow the targets describe);
* photometry, the same for every frame of a sequence: brightness, contrast,
  gamma, per-channel gain (RGB); per frame: a small flicker and sensor noise;
  a Gaussian blur of random width for some sequences.
"""

import numpy as np

from ..engine.errors import RiverFlowError
from ..engine.patches import dataset_format

#: ranges of the domain randomisation (uniform draws)
AUGMENTATION = {
    "brightness": 25.0,        # added grey levels, +-
    "contrast": (0.7, 1.3),    # gain about the sequence mean
    "gamma": (0.7, 1.5),
    "channel_gain": 0.1,       # +- per RGB channel
    "flicker": 0.03,           # +- gain per frame (illumination flicker)
    "noise_sigma": (0.0, 6.0),  # grey levels, per pixel and frame
    "blur_probability": 0.3,
    "blur_sigma": (0.3, 1.2),  # px
    "time_reversal_probability": 0.5,
}

#: least valid (water) share of a random crop; up to 8 crops are tried
MIN_CROP_VALID = 0.2

_LUMA = np.array([0.299, 0.587, 0.114], dtype=np.float32)


def fit_sequence(frames, sequence_length, start=0):
    """``sequence_length`` entries from ``start``; a short sequence is right-padded with its last frame.

    Section 3.1: "Windows were selected deterministically from the start of
    each sequence, and short sequences were right-padded to reach the full
    temporal length."
    """
    n = frames.shape[0]
    if sequence_length is None or sequence_length == n - start:
        return frames[start:]
    window = frames[start:start + sequence_length]
    if window.shape[0] < sequence_length:
        pad = np.repeat(window[-1:], sequence_length - window.shape[0], axis=0)
        window = np.concatenate([window, pad], axis=0)
    return window


class PatchDataset:
    """Instances of one or more patch dataset folders (comma separated string or list).

    ``sequence_length``: frames per item (None: as stored). ``channels``: 3
    (gray replicated) or 1 (RGB to luminance). ``crop_size``: a random square
    crop of this many px (centre crop without ``augment``), None for the whole
    patch; all datasets must then share one patch size.
    """

    def __init__(self, folders, sequence_length=None, channels=3, crop_size=None, augment=False, seed=0):
        self.folders = dataset_format.list_datasets(folders)
        self.sequence_length = None if sequence_length in (None, 0) else int(sequence_length)
        if self.sequence_length is not None and self.sequence_length < 2:
            raise RiverFlowError(f"SEQUENCE_LENGTH must be at least 2 frames, got {sequence_length}.")
        if channels not in (1, 3):
            raise ValueError(f"channels must be 1 or 3, got {channels}")
        self.channels = channels
        self.crop_size = None if not crop_size else int(crop_size)
        self.augment = bool(augment)
        self.seed = int(seed)
        self.epoch = 0
        self.items = []
        self.descriptions = []
        sizes = set()
        for folder in self.folders:
            doc = dataset_format.read_dataset_json(folder)
            rows = dataset_format.read_index(folder)
            self.items.extend((folder, row) for row in rows)
            sizes.add(int(doc["patch_size"]))
            self.descriptions.append({"folder": folder, "count": len(rows), "patch_size": int(doc["patch_size"]),
                                      "sequence_length": int(doc["sequence_length"]),
                                      "channels": int(doc["channels"]), "surveys": list(doc["surveys"])})
        smallest = min(sizes)
        if self.crop_size is None and len(sizes) > 1:
            raise RiverFlowError(f"The patch datasets have different patch sizes {sorted(sizes)} px; give a crop "
                                 f"size of at most {smallest} px so that they can be batched together.")
        if self.crop_size is not None and self.crop_size > smallest:
            raise RiverFlowError(f"The crop size {self.crop_size} px is larger than the smallest patch "
                                 f"({smallest} px). Choose a crop size of at most {smallest} px.")
        self.patch_size = self.crop_size or smallest

    def set_epoch(self, epoch):
        self.epoch = int(epoch)

    def __len__(self):
        return len(self.items)

    def __getitem__(self, index):
        import torch

        folder, row = self.items[index]
        instance = dataset_format.load_instance(folder, row)
        rng = np.random.default_rng([self.seed, self.epoch, int(index)])
        frames = instance["frames"].astype(np.float32)
        if frames.ndim == 3:
            frames = frames[..., None]
        flow = instance["flow"].astype(np.float32)
        valid = instance["valid"].astype(np.float32)
        n = frames.shape[0]
        length = self.sequence_length or n
        start = int(rng.integers(0, n - length + 1)) if self.augment and n > length else 0
        frames = fit_sequence(frames, length, start)
        frames, flow, valid = self._crop(frames, flow, valid, rng)
        colour = frames.shape[-1] == 3
        frames = self._to_channels(frames)
        if self.augment:
            frames, flow, valid = randomise(frames, flow, valid, rng, colour)
        frames = np.clip(frames, 0.0, 255.0)
        return {"frames": torch.from_numpy(np.ascontiguousarray(np.moveaxis(frames, -1, 1))),
                "flow": torch.from_numpy(np.ascontiguousarray(flow)),
                "valid": torch.from_numpy(np.ascontiguousarray(valid))}

    def _crop(self, frames, flow, valid, rng):
        return crop_instance(frames, flow, valid, self.crop_size, rng, self.augment)

    def _to_channels(self, frames):
        if frames.shape[-1] == self.channels:
            return frames
        if self.channels == 3:
            return np.repeat(frames, 3, axis=-1)
        return (frames * _LUMA).sum(axis=-1, keepdims=True)


def crop_instance(frames, flow, valid, size, rng, random=True):
    """A square crop of ``size`` px: random (preferring >= MIN_CROP_VALID water, up to 8 tries) or centred.

    frames (N, P, P, C), flow (2, P, P), valid (P, P); ``size`` None or P: unchanged.
    """
    p = frames.shape[1]
    if size is None or size == p:
        return frames, flow, valid
    if not random:
        top = left = (p - size) // 2
    else:
        best = None
        for _ in range(8):
            top, left = (int(v) for v in rng.integers(0, p - size + 1, size=2))
            share = valid[top:top + size, left:left + size].mean()
            if best is None or share > best[0]:
                best = (share, top, left)
            if share >= MIN_CROP_VALID:
                break
        _, top, left = best
    sl = (slice(top, top + size), slice(left, left + size))
    return frames[:, sl[0], sl[1]], flow[:, sl[0], sl[1]], valid[sl]


def apply_symmetry(frames, flow, valid, quarter_turns=0, transpose=False, reverse_time=False):
    """A symmetry of the square applied to imagery AND vectors (Eq. 5 for multiples of 90 degrees).

    frames (N, P, P, C), flow (2, P, P), valid (P, P). ``quarter_turns``
    counter-clockwise turns of the image (np.rot90): a vector (dx, dy) becomes
    (dy, -dx) per turn; ``transpose`` swaps rows and columns, so (dx, dy)
    becomes (dy, dx); ``reverse_time`` reverses the frames, so the flow
    changes sign.
    """
    for _ in range(quarter_turns % 4):
        frames = np.rot90(frames, 1, axes=(1, 2))
        valid = np.rot90(valid, 1)
        flow = np.stack([np.rot90(flow[1], 1), -np.rot90(flow[0], 1)])
    if transpose:
        frames = frames.transpose(0, 2, 1, 3)
        valid = valid.T
        flow = np.stack([flow[1].T, flow[0].T])
    if reverse_time:
        frames = frames[::-1]
        flow = -flow
    return frames, flow, valid


def randomise(frames, flow, valid, rng, colour=True):
    """Domain randomisation of one item (see the module text); frames (N, P, P, C) float 0..255."""
    a = AUGMENTATION
    frames, flow, valid = apply_symmetry(frames, flow, valid, quarter_turns=int(rng.integers(0, 4)),
                                         transpose=bool(rng.random() < 0.5),
                                         reverse_time=bool(rng.random() < a["time_reversal_probability"]))
    # photometry
    frames = np.array(frames, dtype=np.float32)
    mean = frames.mean()
    contrast = rng.uniform(*a["contrast"])
    frames = (frames - mean) * contrast + mean + rng.uniform(-a["brightness"], a["brightness"])
    if colour and frames.shape[-1] == 3:  # gray sources stay gray
        frames *= 1.0 + rng.uniform(-a["channel_gain"], a["channel_gain"], size=3).astype(np.float32)
    frames *= 1.0 + rng.uniform(-a["flicker"], a["flicker"], size=(frames.shape[0], 1, 1, 1)).astype(np.float32)
    frames = 255.0 * (np.clip(frames, 0.0, 255.0) / 255.0) ** rng.uniform(*a["gamma"])
    if rng.random() < a["blur_probability"]:
        frames = _gaussian_blur(frames, rng.uniform(*a["blur_sigma"]))
    sigma = rng.uniform(*a["noise_sigma"])
    if sigma > 0:
        shape = frames.shape if colour else frames.shape[:-1] + (1,)
        frames = frames + rng.normal(0.0, sigma, size=shape).astype(np.float32)
    return frames.astype(np.float32), flow.astype(np.float32), np.ascontiguousarray(valid)


def _gaussian_blur(frames, sigma):
    import cv2

    out = np.empty_like(frames)
    for i in range(frames.shape[0]):
        blurred = cv2.GaussianBlur(np.ascontiguousarray(frames[i]), (0, 0), sigmaX=sigma)
        out[i] = blurred.reshape(frames[i].shape)
    return out


def collate(items):
    """Stack dict items into a batch (default_collate would do the same; kept explicit and tiny)."""
    import torch

    return {key: torch.stack([item[key] for item in items]) for key in items[0]}
