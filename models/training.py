"""Training MF-RAFT (paper section 3.1): one engine for riverflow:trainmodel and the command line.

Recipe: masked sequence loss with gamma = 0.8 over ``iterations`` updates
(loss.py), AdamW at a fixed learning rate of 1e-4 (the paper's; ``lr_schedule``
"cosine" anneals it instead, see :func:`learning_rate_at`), gradient clipping
at a global norm of 1.0; validation loss = masked L1 of the final (upsampled)
prediction, as the paper reports it; EPE, AAE, FL of the final prediction.

Outputs (only rank 0 writes, every file atomically):

* ``<output_model stem>.checkpoint.safetensors`` beside the output model,
  after every epoch: weights, AdamW state, the log so far. A run with the
  same ``output_model`` resumes after the last completed epoch (a stopped or
  cancelled run loses at most one epoch); raise ``epochs`` to train on;
  delete the checkpoint (or ``resume=False``) to start over;
* when all epochs are done: ``output_log``, CSV with one row per epoch
  (LOG_COLUMNS), a PNG of the curves beside it (``<stem>.png``, like the
  paper's Figure 7), and ``output_model``, weights + metadata (weights.py).
  A failed or cancelled run writes none of these (the progress log shows
  each epoch's numbers as it ends).

Data-parallel: started by ``torchrun`` (WORLD_SIZE > 1 in the environment),
each process trains on its DistributedSampler share, DistributedDataParallel
averages the gradients (NCCL on GPUs, gloo on CPUs), so every rank holds the
same weights after each step.

Reproducibility: the seed fixes the initial weights, the shuffling of each
epoch (seed + epoch) and every augmentation draw (seed, epoch, item), so a
resumed run follows the same path as one that never stopped.
"""

import csv
import hashlib
import json
import math
import os
import random
import time

import numpy as np

from ..engine.atomic import atomic_path
from ..engine.errors import RiverFlowError
from ..engine.progress import Progress
from .training_recipe import CHECKPOINT_FORMATS, LR_SCHEDULES, PRECISIONS, TrainingRecipe  # noqa: F401 (re-exported)

LOG_COLUMNS = ("epoch", "train_loss", "val_loss", "train_epe", "val_epe", "train_aae", "val_aae",
               "train_fl", "val_fl", "seconds")

#: AdamW weight decay (RAFT's training recipe)
WEIGHT_DECAY = 1e-4
#: global gradient-norm clip (section 3.1)
GRAD_CLIP = 1.0
#: the cosine schedule ends at this fraction of the initial learning rate
COSINE_FINAL_FRACTION = 0.01


def learning_rate_at(lr, schedule, step, total_steps):
    """Learning rate of optimizer step ``step`` (0-based) of ``total_steps``.

    "constant": ``lr`` throughout (section 3.1). "cosine": half a cosine from
    ``lr`` down to COSINE_FINAL_FRACTION * ``lr`` at the last step. A function of
    the step number only, so a resumed run follows the same schedule as one that
    never stopped (no scheduler state to save).
    """
    if schedule == "constant" or total_steps <= 1:
        return lr
    t = min(max(step / (total_steps - 1), 0.0), 1.0)
    low = COSINE_FINAL_FRACTION * lr
    return low + 0.5 * (lr - low) * (1.0 + math.cos(math.pi * t))


def checkpoint_path(output_model):
    stem, _ = os.path.splitext(os.path.abspath(output_model))
    return stem + ".checkpoint.safetensors"


def curves_path(output_log):
    stem, _ = os.path.splitext(os.path.abspath(output_log))
    return stem + ".png"


class _Distributed:
    """The torch.distributed set-up when run under torchrun; a no-op single process otherwise."""

    def __init__(self, device_name):
        import torch

        self.world_size = int(os.environ.get("WORLD_SIZE", "1"))
        self.rank = int(os.environ.get("RANK", "0"))
        self.local_rank = int(os.environ.get("LOCAL_RANK", "0"))
        self.enabled = self.world_size > 1
        from .inference import select_device

        device = select_device(device_name)
        if self.enabled:
            import torch.distributed as dist

            if device.type == "cuda":
                device = torch.device(f"cuda:{self.local_rank % torch.cuda.device_count()}")
                torch.cuda.set_device(device)
            else:
                # share the cores between the processes of this machine
                from .inference import cpu_threads

                local = int(os.environ.get("LOCAL_WORLD_SIZE", self.world_size))
                torch.set_num_threads(max(1, cpu_threads() // max(local, 1)))
            if not dist.is_initialized():
                dist.init_process_group("nccl" if device.type == "cuda" else "gloo")
        self.device = device

    @property
    def is_main(self):
        return self.rank == 0

    def sum(self, values):
        """Element-wise sum of a list of floats over all ranks."""
        if not self.enabled:
            return list(values)
        import torch
        import torch.distributed as dist

        t = torch.tensor(list(values), dtype=torch.float64,
                         device=self.device if self.device.type == "cuda" else "cpu")
        dist.all_reduce(t)
        return t.cpu().tolist()

    def barrier(self):
        if self.enabled:
            import torch.distributed as dist

            dist.barrier()

    def close(self):
        if self.enabled:
            import torch.distributed as dist

            if dist.is_initialized():
                dist.destroy_process_group()


def train(train_dirs, val_dirs, output_model, output_log, *args, recipe=None, progress=None, **kwargs):
    """Train MF-RAFT on patch datasets or on the synthetic stream; returns dict(log rows, final metrics,
    output paths, digest, ``stopped``).

    ``train_dirs`` / ``val_dirs``: folders (comma separated string or list);
    ``val_dirs`` may be empty (the validation columns are then NaN).
    ``recipe``: a :class:`~.training_recipe.TrainingRecipe`; without it the
    remaining positional and keyword arguments build one (``epochs``,
    ``batch_size``, ``lr``, ...: its fields). Its fields: ``config``, a name
    of ``mfraft.CONFIGS`` or a dict, ignored when ``init_model``
    (fine-tuning) gives the configuration. ``crop_size``: train on random
    square crops of this many px (validation on centre crops).
    ``steps_per_epoch``: at most this many batches per epoch (a random
    subset), to fit a time budget. ``lr_schedule``: one of LR_SCHEDULES
    (:func:`learning_rate_at`; with ``init_model`` the schedule starts again
    at ``lr``).

    ``stream``: train on instances generated on the fly by the synthetic
    engine (models/stream.py) instead of ``train_dirs`` (then ignored): a dict
    of ``InstanceSampling`` options (``patch_size``, ``points``, ``presets``,
    ...) plus ``validation_instances`` (stream validation worlds, used when
    ``val_dirs`` is empty; 0 = none) and ``worlds`` (0: endless; K: the same K
    worlds over and over, ``stream.WorldChunks``), or True for the defaults;
    ``steps_per_epoch`` is then required. ``workers`` DataLoader processes
    generate the worlds. ``precision`` "bf16": forward pass under bf16
    autocast (CUDA; the loss and the weights stay float32). ``time_limit``
    (seconds): stop after the epoch after which another one would end past
    the limit; the checkpoint is written, the final outputs are not, and
    ``stopped`` is True: the same call resumes. ``checkpoint_format``
    "compact": 24-bit weights and 8-bit AdamW moments (models/compact_state.py;
    the state is rounded so at every epoch end, so resuming stays exact), for
    checkpoints that must travel (the full configuration: about 42 MiB
    instead of 100); the output model then also holds 24-bit weights.
    """
    import torch

    from .weights import check_state_matches, read_model_file

    if recipe is None:
        recipe = TrainingRecipe(*args, **kwargs)
    elif args or kwargs:
        raise TypeError("train: give either a TrainingRecipe or its fields, not both")
    recipe.validate()
    progress = progress or Progress()
    started = time.time()

    dist = _Distributed(recipe.device)
    try:
        _seed_everything(recipe.seed)
        model = _build_network(recipe, dist, progress)
        data = _TrainingData(recipe, train_dirs, val_dirs, dist, model.config["in_channels"])
        optimizer = torch.optim.AdamW(model.parameters(), lr=recipe.lr, weight_decay=WEIGHT_DECAY)
        metadata = _recipe_metadata(recipe, dist, data)

        rows, start_epoch = [], 0
        ckpt = checkpoint_path(output_model)
        if recipe.resume and os.path.isfile(ckpt):
            rows, start_epoch = _resume(ckpt, model, optimizer, data.sequence_length, check_state_matches,
                                        read_model_file, dist.device)
            progress.info(f"Resuming from {ckpt} after epoch {start_epoch} of {recipe.epochs}.")

        net = _parallel(model, dist, data.sequence_length)
        if dist.is_main:
            progress.info(f"MF-RAFT {_parameter_count(model):,} parameters, {data.describe()}, "
                          f"{dist.world_size} process(es) on {dist.device}"
                          f"{', bf16 autocast' if recipe.precision == 'bf16' else ''}.")
        autocast = _autocast(recipe.precision, dist.device)
        stopped = False

        todo = max(recipe.epochs - start_epoch, 1)
        for epoch in range(start_epoch, recipe.epochs):
            began = time.time()
            epoch_progress = progress.sub((epoch - start_epoch) / todo, (epoch - start_epoch + 1) / todo)
            train_loss, train_metrics = _train_epoch(net, model, optimizer, data, recipe, epoch, dist, autocast,
                                                     epoch_progress)
            val_loss, val_metrics = _validate(model, data, recipe, dist, autocast, epoch_progress)
            row = {"epoch": epoch + 1, "train_loss": train_loss, "val_loss": val_loss,
                   "train_epe": train_metrics["epe"], "val_epe": val_metrics["epe"],
                   "train_aae": train_metrics["aae"], "val_aae": val_metrics["aae"],
                   "train_fl": train_metrics["fl"], "val_fl": val_metrics["fl"],
                   "seconds": round(time.time() - began, 3)}
            rows.append(row)
            _end_of_epoch(ckpt, model, optimizer, data, rows, metadata, recipe, dist, progress)
            dist.barrier()
            epoch_progress.update(1.0)
            if recipe.time_limit and epoch + 1 < recipe.epochs and _past_time_limit(recipe, started, row, dist,
                                                                                     progress, epoch, ckpt):
                stopped = True
                break

        digest = state_digest(model)
        final = rows[-1] if rows else {}
        metrics = {k: final[k] for k in LOG_COLUMNS if k in final}
        if dist.is_main and not stopped:
            _write_outputs(output_model, output_log, model, optimizer, data, rows, metadata, metrics, recipe,
                           progress)
        dist.barrier()
        progress.update(1.0)
        return {"rows": rows, "metrics": metrics, "output_model": os.path.abspath(output_model),
                "output_log": os.path.abspath(output_log), "curves": curves_path(output_log),
                "checkpoint": ckpt, "digest": digest, "rank": dist.rank, "world_size": dist.world_size,
                "stopped": stopped}
    finally:
        dist.close()


def _parameter_count(model):
    from .mfraft import parameter_count

    return parameter_count(model)


def _build_network(recipe, dist, progress):
    """A new MF-RAFT of ``recipe.config``, or the one of ``recipe.init_model`` with its weights (fine-tuning)."""
    from .mfraft import build_mfraft, config_for
    from .weights import check_state_matches, read_model_file

    if recipe.init_model:
        state, _, init_meta = read_model_file(recipe.init_model)
        model = build_mfraft(init_meta["config"])
        check_state_matches(model, state, f"INIT_MODEL {recipe.init_model}")
        model.load_state_dict(state)
        progress.info(f"Fine-tuning {recipe.init_model} (configuration {init_meta.get('config_name')}).")
    else:
        model = build_mfraft(config_for(recipe.config))
    model.to(dist.device)
    return model


class _TrainingData:
    """The training and validation batches of a run: patch datasets, or the synthetic stream."""

    def __init__(self, recipe, train_dirs, val_dirs, dist, channels):
        from .dataset import PatchDataset

        self.stream = bool(recipe.stream)
        has_val = bool(val_dirs.strip(" ,")) if isinstance(val_dirs, str) else bool(val_dirs)
        self.val_set = PatchDataset(val_dirs, recipe.sequence_length, channels, recipe.crop_size, augment=False,
                                    seed=recipe.seed) if has_val else None
        if self.stream:
            self.loaders = _StreamLoaders(recipe.stream, recipe.sequence_length, recipe.crop_size, recipe.augment,
                                          recipe.seed, dist, recipe.steps_per_epoch, recipe.workers,
                                          recipe.batch_size, channels, self.val_set)
            self.train_set = self.loaders
            self.sequence_length = self.loaders.sequence_length
        else:
            self.train_set = PatchDataset(train_dirs, recipe.sequence_length, channels, recipe.crop_size,
                                          augment=recipe.augment, seed=recipe.seed)
            self.sequence_length = recipe.sequence_length or self.train_set.descriptions[0]["sequence_length"]
            self.loaders = _Loaders(self.train_set, self.val_set, recipe.batch_size, recipe.seed, dist,
                                    recipe.steps_per_epoch, recipe.workers)
        self.workers = recipe.workers

    def descriptions(self):
        """The ``training_data`` metadata of the output model."""
        out = {"train": self.train_set.descriptions,
               "validation": self.val_set.descriptions if self.val_set else
               (self.loaders.validation_descriptions if self.stream else [])}
        if self.stream:  # the velocity step sizes its tiles from the patch size (flow_methods.preferred_tile_size)
            out["patches"] = self.loaders.patches
        return out

    def has_validation(self):
        return self.val_set is not None or (self.stream and self.loaders.validation_count())

    def describe(self):
        what = (f"the synthetic stream ({self.loaders.per_world} instances per world, {self.workers} worker(s))"
                if self.stream else f"{len(self.train_set)} training instances")
        validation = self.loaders.validation_count() if self.stream else (len(self.val_set) if self.val_set else 0)
        return f"{what}, {validation} validation"


def _recipe_metadata(recipe, dist, data):
    """The ``recipe`` and ``training_data`` stored with the checkpoint and the output model."""
    import torch

    return {"recipe": {"epochs": recipe.epochs, "batch_size": recipe.batch_size, "world_size": dist.world_size,
                       "lr": recipe.lr, "lr_schedule": recipe.lr_schedule, "optimizer": "AdamW",
                       "weight_decay": WEIGHT_DECAY, "grad_clip": GRAD_CLIP,
                       "iterations": recipe.iterations, "gamma": recipe.gamma,
                       "sequence_length": int(data.sequence_length), "crop_size": recipe.crop_size,
                       "augment": bool(recipe.augment), "steps_per_epoch": recipe.steps_per_epoch,
                       "seed": recipe.seed,
                       "init_model": os.path.basename(recipe.init_model) if recipe.init_model else None,
                       "device": dist.device.type, "torch": torch.__version__, "precision": recipe.precision,
                       "checkpoint_format": recipe.checkpoint_format,
                       "data": "stream" if recipe.stream else "patch datasets"},
            "training_data": data.descriptions()}


def _parallel(model, dist, sequence_length):
    """The model as trained: wrapped in DistributedDataParallel under torchrun, itself otherwise."""
    if not dist.enabled:
        return model
    from torch.nn.parallel import DistributedDataParallel

    # N = 2 (two-frame RAFT) leaves the Fuse-GRU without gradients; DDP must be told so
    return DistributedDataParallel(model, device_ids=[dist.device] if dist.device.type == "cuda" else None,
                                   find_unused_parameters=int(sequence_length) < 3)


#: the per-pixel error sums of loss.flow_error_sums, in the order the ranks reduce them
_ERROR_SUMS = ("count", "epe", "aae_deg", "outliers")


def _reduced(dist, loss_sum, batches, sums):
    """Loss per batch and flow metrics summed over every rank (one all-reduce, for training and validation)."""
    from .loss import flow_metrics

    loss, count, *error_sums = dist.sum([loss_sum, batches] + [sums.get(k, 0.0) for k in _ERROR_SUMS])
    return loss / max(count, 1), flow_metrics(dict(zip(_ERROR_SUMS, error_sums)))


def _train_epoch(net, model, optimizer, data, recipe, epoch, dist, autocast, progress):
    """One epoch of AdamW steps on the masked sequence loss; returns (loss, metrics) over every rank."""
    import torch

    from .loss import add_sums, flow_error_sums, sequence_loss

    net.train()
    loss_sum, batches, sums = 0.0, 0, {}
    batches_total = data.loaders.train_batches(epoch)
    for b, batch in enumerate(data.loaders.train(epoch)):
        step_lr = learning_rate_at(recipe.lr, recipe.lr_schedule, epoch * batches_total + b,
                                   recipe.epochs * batches_total)
        for group in optimizer.param_groups:
            group["lr"] = step_lr
        frames, flow, valid = (batch[k].to(dist.device) for k in ("frames", "flow", "valid"))
        with autocast():
            predictions = net(frames, iterations=recipe.iterations)
        # the loss in float32 whatever the forward pass ran in
        predictions = [p.float() for p in predictions]
        loss = sequence_loss(predictions, flow, valid, recipe.gamma)
        value = float(loss.detach())  # detached: PyTorch 2.6+ warns when a graph's tensor becomes a number
        if not math.isfinite(value):
            raise RiverFlowError(f"The training loss became {value} in epoch {epoch + 1}. Lower "
                                 "LEARNING_RATE, or check the dataset's flow targets.")
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), GRAD_CLIP)
        optimizer.step()
        loss_sum += value
        batches += 1
        add_sums(sums, flow_error_sums(predictions[-1].detach(), flow, valid))
        progress.update(0.9 * (b + 1) / max(batches_total, 1),
                        f"epoch {epoch + 1}/{recipe.epochs} batch {b + 1}/{batches_total}")
    return _reduced(dist, loss_sum, batches, sums)


def _validate(model, data, recipe, dist, autocast, progress):
    """Masked L1 and flow metrics of the final prediction on the validation batches (NaN without any)."""
    import torch

    from .loss import add_sums, flow_error_sums, masked_l1

    if not data.has_validation():
        return math.nan, {"epe": math.nan, "aae": math.nan, "fl": math.nan}
    model.eval()
    loss_sum, batches, sums = 0.0, 0, {}
    with torch.no_grad():
        for batch in data.loaders.validation():
            frames, flow, valid = (batch[k].to(dist.device) for k in ("frames", "flow", "valid"))
            with autocast():
                final = model(frames, iterations=recipe.iterations, all_iterations=False)[-1].float()
            loss_sum += float(masked_l1(final, flow, valid))
            batches += 1
            add_sums(sums, flow_error_sums(final, flow, valid))
            progress.check_cancelled()
    return _reduced(dist, loss_sum, batches, sums)


def _end_of_epoch(ckpt, model, optimizer, data, rows, metadata, recipe, dist, progress):
    """Round the state (compact checkpoints), write the checkpoint and log the epoch (rank 0)."""
    from .weights import save_model

    compact = recipe.checkpoint_format == "compact"
    if compact:
        from .compact_state import round_training_state

        round_training_state(model, optimizer)  # on every rank: the replicas stay identical
    if dist.is_main:
        _save_checkpoint(ckpt, model, optimizer, data.sequence_length, rows, save_model, metadata["recipe"],
                         metadata["training_data"], compact)
        row = rows[-1]
        progress.info(f"epoch {row['epoch']}/{recipe.epochs}: train loss {row['train_loss']:.4f} "
                      f"EPE {row['train_epe']:.3f} px | validation loss {row['val_loss']:.4f} "
                      f"EPE {row['val_epe']:.3f} px "
                      f"AAE {row['val_aae']:.2f} deg FL {row['val_fl']:.2f} % "
                      f"({row['seconds']:.0f} s)")


def _past_time_limit(recipe, started, row, dist, progress, epoch, ckpt):
    """Whether another epoch would end past ``time_limit``: every rank decides on rank 0's clock, so that
    all stop after the same epoch."""
    elapsed, last = dist.sum([time.time() - started if dist.is_main else 0.0,
                              row["seconds"] if dist.is_main else 0.0])
    if elapsed + last <= float(recipe.time_limit):
        return False
    if dist.is_main:
        progress.info(f"Time limit {float(recipe.time_limit):.0f} s: stopped after epoch {epoch + 1} of "
                      f"{recipe.epochs} ({elapsed:.0f} s); the same command resumes from {ckpt}.")
    return True


def _write_outputs(output_model, output_log, model, optimizer, data, rows, metadata, metrics, recipe, progress):
    """The log CSV, its curves PNG and the output model (rank 0, after the last epoch)."""
    from .weights import save_model

    write_log(output_log, rows)
    try:
        plot_curves(curves_path(output_log), rows)
    except ImportError:
        progress.info("matplotlib is not installed: no PNG of the training curves (the CSV has them).")
    compact_model = None
    if recipe.checkpoint_format == "compact":
        from .compact_state import encode_state

        # the weights were rounded to 24 bits at the last epoch end: stored so, they are exact
        compact_model = {k: v for k, v in encode_state(model, optimizer).items()
                         if k.startswith(("model24", "model."))}
    save_model(output_model, model, data.sequence_length, training_data=metadata["training_data"],
               recipe=metadata["recipe"], metrics=metrics, compact_tensors=compact_model)


class _Loaders:
    """Train / validation DataLoaders with per-epoch shuffling (DistributedSampler under torchrun)."""

    def __init__(self, train_set, val_set, batch_size, seed, dist, steps_per_epoch, workers):
        self.train_set, self.val_set = train_set, val_set
        self.batch_size, self.seed, self.dist = batch_size, seed, dist
        self.steps_per_epoch = int(steps_per_epoch) if steps_per_epoch else None
        self.workers = int(workers)

    def _indices(self, epoch):
        import torch

        g = torch.Generator()
        g.manual_seed(self.seed + epoch)
        order = torch.randperm(len(self.train_set), generator=g).tolist()
        if self.steps_per_epoch:
            need = self.steps_per_epoch * self.batch_size * self.dist.world_size
            while len(order) < need:  # fewer instances than the budget: go round again
                order += torch.randperm(len(self.train_set), generator=g).tolist()
            order = order[:need]
        # every rank takes the same number of items (the shorter ones repeat their first), as DistributedSampler
        world, rank = self.dist.world_size, self.dist.rank
        per_rank = -(-len(order) // world)
        order += order[:per_rank * world - len(order)]
        return order[rank::world]

    def train_batches(self, epoch):
        return -(-len(self._indices(epoch)) // self.batch_size)

    def train(self, epoch):
        import torch

        self.train_set.set_epoch(epoch)
        from .dataset import collate

        return torch.utils.data.DataLoader(self.train_set, batch_size=self.batch_size,
                                           sampler=self._indices(epoch), collate_fn=collate,
                                           num_workers=self.workers, drop_last=False)

    def validation(self):
        import torch

        from .dataset import collate

        world, rank = self.dist.world_size, self.dist.rank
        indices = list(range(rank, len(self.val_set), world))  # no padding: each item counted once
        return torch.utils.data.DataLoader(self.val_set, batch_size=self.batch_size, sampler=indices,
                                           collate_fn=collate, num_workers=self.workers)


class _StreamLoaders:
    """The ``_Loaders`` interface over the synthetic stream (models/stream.py).

    Epoch ``e`` is steps ``e * steps_per_epoch ..`` of the stream, so a resumed run
    regenerates the batches it would have seen. Validation: ``val_set`` (patch
    datasets) when given, else the stream's validation worlds, generated once.
    """

    def __init__(self, options, sequence_length, crop_size, augment, seed, dist, steps_per_epoch, workers,
                 batch_size, channels, val_set):
        from .stream import DEFAULT_VALIDATION_INSTANCES, StreamBatches, WorldChunks, stream_options

        options = dict(options) if isinstance(options, dict) else {}
        self.val_instances = int(options.pop("validation_instances", DEFAULT_VALIDATION_INSTANCES))
        worlds = int(options.pop("worlds", 0))
        if sequence_length:
            options["sequence_length"] = int(sequence_length)
        sampling = stream_options(**options)
        self.sequence_length = sampling.sequence_length
        self.patches = {"patch_size": sampling.patch_size, "sequence_length": sampling.sequence_length,
                        "resolution_factors": list(sampling.resolution_factors), "strides": list(sampling.strides),
                        "strides_small_preset": list(sampling.small_strides), "points_per_world": sampling.points,
                        "reference": "FEM mesh of each world interpolated on its stack grid"}
        self.steps_per_epoch = int(steps_per_epoch)
        self.val_set, self.batch_size, self.dist, self.workers = val_set, batch_size, dist, workers
        chunks = WorldChunks(sampling, seed, "train", crop_size, augment, worlds)
        self.per_world = chunks.per_world
        self.batches = StreamBatches(chunks, batch_size, channels, dist.rank, dist.world_size, workers)
        self.descriptions = [chunks.description()]
        self._val = None
        self.validation_descriptions = []
        if val_set is None and self.val_instances > 0:
            val_chunks = WorldChunks(sampling, seed, "validation", crop_size, augment=False)
            self.val_batches = StreamBatches(val_chunks, batch_size, channels, dist.rank, dist.world_size, workers)
            self.validation_descriptions = [dict(val_chunks.description(), instances=self.validation_count())]

    def validation_count(self):
        if self.val_set is not None:
            return len(self.val_set)
        return -(-self.val_instances // self.per_world) * self.per_world if self.val_instances > 0 else 0

    def train_batches(self, epoch):
        return self.steps_per_epoch

    def train(self, epoch):
        return self.batches.steps(epoch * self.steps_per_epoch, self.steps_per_epoch)

    def validation(self):
        if self.val_set is not None:
            return _Loaders(None, self.val_set, self.batch_size, 0, self.dist, None, self.workers).validation()
        if self._val is None:
            self._val = self.val_batches.validation(self.val_instances)
        return self._val


def _autocast(precision, device):
    """A context manager factory: bf16 autocast on the device, or nothing."""
    import contextlib

    if precision != "bf16":
        return contextlib.nullcontext
    import torch

    return lambda: torch.autocast(device_type=device.type, dtype=torch.bfloat16)


def _seed_everything(seed):
    import torch

    random.seed(seed)
    np.random.seed(seed % 2 ** 32)
    torch.manual_seed(seed)


def state_digest(model):
    """SHA-256 of every weight and buffer (sorted by name): equal digests = bit-identical models."""
    h = hashlib.sha256()
    for name, value in sorted(model.state_dict().items()):
        h.update(name.encode())
        h.update(value.detach().cpu().contiguous().numpy().tobytes())
    return h.hexdigest()


# --- checkpoints -----------------------------------------------------------

def _save_checkpoint(path, model, optimizer, sequence_length, rows, save_model, recipe, training_data,
                     compact=False):
    tensors, scalars = {}, {}
    for index, state in optimizer.state_dict()["state"].items():
        for key, value in state.items():
            name = f"optimizer.{index}.{key}"
            if hasattr(value, "detach"):
                tensors[name] = value.detach().cpu()
            else:
                scalars[name] = value
    compact_tensors = None
    if compact:
        from .compact_state import encode_state

        compact_tensors = encode_state(model, optimizer)
    save_model(path, model, sequence_length, training_data=training_data, recipe=recipe,
               extra={"checkpoint_rows": rows, "optimizer_scalars": scalars, "epoch": len(rows)},
               extra_tensors=tensors, compact_tensors=compact_tensors)


def _resume(path, model, optimizer, sequence_length, check_state_matches, read_model_file, device):
    import torch

    state, others, meta = read_model_file(path)
    if json.dumps(meta["config"], sort_keys=True) != json.dumps(model.config, sort_keys=True):
        differ = sorted(k for k in set(meta["config"]) | set(model.config)
                        if meta["config"].get(k) != model.config.get(k))
        raise RiverFlowError(f"The checkpoint {path} was trained with another MF-RAFT configuration "
                             f"(differs in {', '.join(differ)}). Choose another OUTPUT_MODEL, or delete the "
                             "checkpoint to start over.")
    check_state_matches(model, state, f"Checkpoint {path}")
    if int(meta.get("sequence_length", 0)) != int(sequence_length):
        raise RiverFlowError(f"The checkpoint {path} was trained with SEQUENCE_LENGTH {meta.get('sequence_length')}, "
                             f"this run asks for {sequence_length}. Use the same SEQUENCE_LENGTH to resume, or "
                             "delete the checkpoint to start over.")
    model.load_state_dict(state)
    scalars = json.loads(meta.get("optimizer_scalars", "{}"))
    opt_state = {}
    for name, value in list(others.items()) + list(scalars.items()):
        if not name.startswith("optimizer."):
            continue
        _, index, key = name.split(".", 2)
        opt_state.setdefault(int(index), {})[key] = value.to(device) if hasattr(value, "to") and key != "step" \
            else value
    template = optimizer.state_dict()
    optimizer.load_state_dict({"state": opt_state, "param_groups": template["param_groups"]})
    rows = json.loads(meta.get("checkpoint_rows", "[]"))
    return rows, len(rows)


# --- the log ---------------------------------------------------------------

def write_log(path, rows):
    """The per-epoch CSV (LOG_COLUMNS), atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as out:
            writer = csv.DictWriter(out, fieldnames=LOG_COLUMNS)
            writer.writeheader()
            for row in rows:
                writer.writerow({k: _fmt(row.get(k)) for k in LOG_COLUMNS})


def read_log(path):
    with open(path, newline="", encoding="utf-8") as f:
        return [{k: (int(v) if k == "epoch" else float(v)) for k, v in row.items()} for row in csv.DictReader(f)]


def _fmt(value):
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.6g}"
    return value


def plot_curves(path, rows):
    """PNG of EPE, AAE, loss and FL per epoch, train solid and validation dashed (the paper's Figure 7)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    epochs = [r["epoch"] for r in rows]
    fig = Figure(figsize=(10, 7), dpi=100)
    panels = (("epe", "(a) Endpoint error EPE [px]"), ("aae", "(b) Average angular error AAE [deg]"),
              ("loss", "(c) Loss"), ("fl", "(d) Outliers FL [%] (EPE > 3 px and > 5 %)"))
    for i, (key, title) in enumerate(panels):
        ax = fig.add_subplot(2, 2, i + 1)
        ax.plot(epochs, [r[f"train_{key}"] for r in rows], "-o", color="tab:blue", ms=3, label="train")
        ax.plot(epochs, [r[f"val_{key}"] for r in rows], "--o", color="tab:orange", ms=3, label="validation")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("epoch")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
