"""On-the-fly synthetic training data for MF-RAFT (issue 21): no GDAL, no files, no end.

The engine's in-memory chain (``engine.patches.synthetic.world_instances``:
world, FEM supervision, renderer, orthorectification onto the patch grid,
rotated multi-resolution multi-stride patches) turned into batches, generated
in DataLoader worker processes while the network trains.

Reproducibility. Everything is a function of the run's seed and of the step,
never of the number of workers or of their timing:

* chunk ``c`` of a split is every instance of one world, whose seed is drawn
  from ``(seed, split, c)`` (:func:`world_seed`, at least ``FIRST_WORLD_SEED`` so
  the recipe's surveys 101-106 / 201 and the held-out 301 are never drawn);
  each of its instances is cropped and domain-randomised (``dataset.AUGMENTATION``,
  the symmetries moving images and vectors together) with a generator seeded by
  ``(seed, c, instance)``;
* rank ``r`` of ``R`` processes (torchrun) reads the chunks ``m * R + r``;
  a *window* of B chunks (B = batch size) holds B x G instances (G per world),
  shuffled by a generator seeded by ``(seed, window, rank)`` and cut into G
  batches: every batch mixes up to B worlds;
* step ``s`` is batch ``s mod G`` of window ``s div G``, so a run resumed at
  step ``s`` regenerates exactly the batches an uninterrupted run saw.

The DataLoader returns chunks in index order whatever ``workers`` is (each
worker builds whole worlds; nothing is shared between them).
"""

import numpy as np

from ..engine.errors import RiverFlowError
from .dataset import crop_instance, randomise

#: world seeds start here: the file-based recipe's surveys (101-106, 201) and the held-out ones (301)
#: are below it
FIRST_WORLD_SEED = 10_000
SPLITS = {"train": 0x7A1, "validation": 0x7A2}
#: instances of stream validation worlds (seed space of their own, never trained on), centre crops
DEFAULT_VALIDATION_INSTANCES = 48


def world_seed(seed, split, index):
    """Seed of world ``index`` of ``split`` ("train" / "validation") in a run seeded ``seed``."""
    state = np.random.SeedSequence([int(seed), SPLITS[split], int(index)]).generate_state(1, np.uint32)[0]
    return FIRST_WORLD_SEED + int(state)


def stream_options(sampling=None, **overrides):
    """An ``engine.patches.synthetic.InstanceSampling`` from keyword options (None values ignored)."""
    import dataclasses

    from ..engine.patches.synthetic import InstanceSampling

    base = sampling or InstanceSampling()
    clean = {k: (tuple(v) if isinstance(v, list) else v) for k, v in overrides.items() if v is not None}
    return dataclasses.replace(base, **clean).check()


class WorldChunks:
    """Map-style torch Dataset: item ``c`` = every instance of world ``c`` of ``split``, as tensors.

    ``worlds``: see the attribute. ``frames`` float32 (G, N, 1, S, S) 0..255 (gray; :func:`to_batch` gives the
    network's channels), ``flow`` (G, 2, S, S) px per stride, ``valid`` (G, S, S);
    S = ``crop_size`` or the patch size. ``augment``: random crops + domain
    randomisation; without it centre crops and the instances as rendered.
    """

    def __init__(self, sampling, seed=0, split="train", crop_size=None, augment=True, worlds=0):
        self.sampling = sampling
        #: 0: a new world for every chunk; K > 0: chunk c renders world c mod K (a finite stream, to
        #: overfit a few worlds in tests or to train on the same worlds as another run)
        self.worlds = int(worlds)
        self._cache = (None, None)
        self.seed = int(seed)
        self.split = split
        self.crop_size = None if not crop_size else int(crop_size)
        if self.crop_size and self.crop_size > sampling.patch_size:
            raise RiverFlowError(f"The crop size {self.crop_size} px is larger than the stream's patch size "
                                 f"({sampling.patch_size} px). Choose a crop size of at most "
                                 f"{sampling.patch_size} px, or a larger patch size.")
        self.augment = bool(augment)
        self.per_world = sampling.instances_per_world()

    def __len__(self):
        return 2 ** 31 - 1  # endless; samplers name the chunks they need

    def __getitem__(self, chunk):
        import torch

        from ..engine.patches.synthetic import world_instances

        index = int(chunk) % self.worlds if self.worlds else int(chunk)
        if self._cache[0] != index:  # one world per process kept: a finite stream renders it once
            self._cache = (index, world_instances(world_seed(self.seed, self.split, index), self.sampling))
        instances = self._cache[1]
        frames, flows, valids = [], [], []
        for g, inst in enumerate(instances):
            rng = np.random.default_rng([self.seed, SPLITS[self.split], int(chunk), g])
            f = inst["frames"].astype(np.float32)[..., None]
            f, flow, valid = crop_instance(f, inst["flow"], inst["valid"].astype(np.float32), self.crop_size, rng,
                                           self.augment)
            if self.augment:
                f, flow, valid = randomise(f, flow, valid, rng, colour=False)
            f = np.clip(f, 0.0, 255.0)
            frames.append(np.ascontiguousarray(np.moveaxis(f, -1, 1)))
            flows.append(np.ascontiguousarray(flow, dtype=np.float32))
            valids.append(np.ascontiguousarray(valid, dtype=np.float32))
        return {"frames": torch.from_numpy(np.stack(frames)), "flow": torch.from_numpy(np.stack(flows)),
                "valid": torch.from_numpy(np.stack(valids)),
                "meta": [inst["meta"] for inst in instances]}

    def description(self):
        import dataclasses

        return {"stream": "engine.patches.synthetic", "split": self.split, "seed": self.seed, "worlds": self.worlds,
                "instances_per_world": self.per_world, "crop_size": self.crop_size, "augment": self.augment,
                "sampling": {k: (list(v) if isinstance(v, tuple) else v)
                             for k, v in dataclasses.asdict(self.sampling).items()}}


def to_batch(frames, flow, valid, channels):
    """Gray (B, N, 1, S, S) frames to the network's ``channels`` (replicated, as PatchDataset does)."""
    if channels != frames.shape[2]:
        frames = frames.expand(-1, -1, channels, -1, -1).contiguous()
    return {"frames": frames, "flow": flow, "valid": valid}


def _worker_init(_):
    import cv2

    cv2.setNumThreads(1)  # one core per worker process: the workers are the parallelism


class StreamBatches:
    """The training batches of one rank: step ``s`` -> the same batch on every run (module text)."""

    def __init__(self, chunks, batch_size, channels, rank=0, world_size=1, workers=0):
        self.chunks, self.batch_size, self.channels = chunks, int(batch_size), int(channels)
        self.rank, self.world_size, self.workers = int(rank), int(world_size), int(workers)
        self.per_world = chunks.per_world

    def _chunk_ids(self, first_window, last_window):
        b, r, n = self.batch_size, self.rank, self.world_size
        return [(m * n + r) for m in range(first_window * b, last_window * b)]

    def _loader(self, ids):
        import torch

        return torch.utils.data.DataLoader(self.chunks, batch_size=None, sampler=ids, num_workers=self.workers,
                                           worker_init_fn=_worker_init if self.workers else None)

    def steps(self, first_step, count):
        """Batches of steps ``first_step .. first_step + count - 1`` (dicts of tensors)."""
        import torch

        if count <= 0:
            return
        g, b = self.per_world, self.batch_size
        first_window, last_window = first_step // g, (first_step + count - 1) // g + 1
        window, pending = first_window, []
        step = first_step
        for chunk in self._loader(self._chunk_ids(first_window, last_window)):
            pending.append(chunk)
            if len(pending) < b:
                continue
            merged = {k: torch.cat([c[k] for c in pending]) for k in ("frames", "flow", "valid")}
            order = np.random.default_rng([self.chunks.seed, window, self.rank, 0xB47]).permutation(g * b)
            pending = []
            for j in range(g):
                s = window * g + j
                if s < step or s >= first_step + count:
                    continue
                pick = torch.from_numpy(order[j * b:(j + 1) * b])
                yield to_batch(merged["frames"][pick], merged["flow"][pick], merged["valid"][pick], self.channels)
                step = s + 1
            window += 1

    def validation(self, instances):
        """Validation batches of this rank's share of ``instances`` (the first chunks of ``chunks``)."""
        import torch

        count = -(-int(instances) // self.per_world)
        ids = list(range(self.rank, count, self.world_size))
        items = {"frames": [], "flow": [], "valid": []}
        for chunk in self._loader(ids):
            for k in items:
                items[k].append(chunk[k])
        if not ids:
            return []
        merged = {k: torch.cat(v) for k, v in items.items()}
        total = len(merged["flow"])
        return [to_batch(merged["frames"][i:i + self.batch_size], merged["flow"][i:i + self.batch_size],
                         merged["valid"][i:i + self.batch_size], self.channels)
                for i in range(0, total, self.batch_size)]


#: StreamClips: frames each stream world's instances are rendered with (one stack frame apart); the
#: held-out surveys' clips are 30 frames
CLIP_RENDER_FRAMES = 40
#: windows drawn from each rendered instance (other strides, lengths and starts of the same clip)
CLIP_WINDOWS_PER_INSTANCE = 2


class StreamClips:
    """Map-style Dataset: item ``c`` = windows of stream world ``c`` as the engine hands them to weights
    trained with the temporal median removed (``exact_motion.make_clip_instance`` for survey imagery).

    Every instance of the world is rendered as a clip of :data:`CLIP_RENDER_FRAMES` consecutive frames
    (FEM target per frame); each window draws a network stride ``s`` (1-4 frames), a stack length
    ``M`` (10 frames up to the clip, log-uniform) and its start, randomises the clip's photometry as a
    video (``dataset.randomise``), removes the median of the ``M`` frames and normalises the contrast
    (``exact_motion.window_with_median_removed``); the target is the per-frame FEM flow times ``s``
    (steady flow). Returns ``frames`` (K, N, 1, S, S), ``flow`` (K, 2, S, S), ``valid`` (K, S, S) tensors.
    """

    def __init__(self, seed=0, sequence_length=6, patch_size=128, split="train"):
        self.seed, self.split, self.n = int(seed), split, int(sequence_length)
        self.sampling = stream_options(sequence_length=CLIP_RENDER_FRAMES, strides=(1,), small_strides=(1,),
                                       patch_size=int(patch_size))

    def __len__(self):
        return 2 ** 31 - 1

    def __getitem__(self, chunk):
        import math

        import torch

        from ..engine.patches.synthetic import world_instances
        from .exact_motion import CLIP_FRAMES, CLIP_STRIDES, window_with_median_removed

        instances = world_instances(world_seed(self.seed, self.split, int(chunk)), self.sampling)
        frames, flows, valids = [], [], []
        for g, inst in enumerate(instances):
            clip_all = inst["frames"].astype(np.float32)
            total = clip_all.shape[0]
            for k in range(CLIP_WINDOWS_PER_INSTANCE):
                rng = np.random.default_rng([self.seed, SPLITS[self.split], int(chunk), g, k])
                strides = [s for s in range(CLIP_STRIDES[0], CLIP_STRIDES[1] + 1) if (self.n - 1) * s + 1 <= total]
                stride = int(rng.choice(strides))
                lo = max((self.n - 1) * stride + 1, CLIP_FRAMES[0])
                length = min(total, int(round(math.exp(rng.uniform(math.log(lo), math.log(max(lo, total)))))))
                offset = int(rng.integers(0, total - length + 1))
                clip = clip_all[offset:offset + length, ..., None]
                clip, flow, valid = randomise(clip, inst["flow"] * stride, inst["valid"].astype(np.float32), rng,
                                              colour=False)
                window = window_with_median_removed(rng, np.clip(clip[..., 0], 0.0, 255.0), stride, self.n)
                frames.append(window[:, None])
                flows.append(np.ascontiguousarray(flow, dtype=np.float32))
                valids.append(np.ascontiguousarray(valid, dtype=np.float32))
        return {"frames": torch.from_numpy(np.stack(frames)), "flow": torch.from_numpy(np.stack(flows)),
                "valid": torch.from_numpy(np.stack(valids))}
