#!/usr/bin/env python3
"""Fine-tune MF-RAFT weights on exact-motion instances (``models/exact_motion.py``).

    python3 scripts/finetune_exact_motion.py --steps 1200 --output /tmp/exact.safetensors

Starts from the bundled weights (or ``--init``), trains with the recipe's loss (sequence loss,
gamma 0.8, 12 iterations, gradient clipping 1.0) on 64 px instances (``--crop``; train at the size the network is run at: the bundled
weights' reading grows with the window, see models/README.md), AdamW with a cosine decay,
seeded; writes a checkpoint every ``--save-every`` steps (``<output>.step<k>.safetensors``) and the
final weights, each with the step count and the last losses in the metadata. ``--clips`` trains on
windows of whole rendered stacks prepared as the engine prepares them with the temporal median removed
(``exact_motion.make_clip_instance``); the weights then say so in their ``input`` metadata, and the
engine removes the median before them on every clip. Whether the result
replaces the bundled weights is decided by ``benchmarks/bench_heldout.py --weights`` and
``benchmarks/bench_exact_motion.py``, never by this script's loss.
"""

import argparse
import os
import time

from package_link import import_checkout

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--init", default=None, help="weights to start from (default: the bundled MF-RAFT weights)")
    p.add_argument("--output", required=True)
    p.add_argument("--steps", type=int, default=1200)
    p.add_argument("--batch", type=int, default=4)
    p.add_argument("--crop", type=int, default=64)
    p.add_argument("--crops", default=None, metavar="A,B,...",
                   help="exact-motion batches cycle through these window sizes (px) instead of --crop, so that "
                        "the reading does not depend on the window (the tile edge, and the seams it makes); "
                        "the stream batches keep --crop")
    p.add_argument("--lr", type=float, default=1e-4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--save-every", type=int, default=200)
    p.add_argument("--stream-every", type=int, default=0, metavar="K",
                   help="every K-th step trains on a batch of the synthetic stream (models/stream.py: rendered, "
                        "orthorectified worlds with FEM targets) at the same crop size instead of exact motion; "
                        "0: exact motion only")
    p.add_argument("--clips", action="store_true",
                   help="train on windows of whole rendered stacks with the stack's temporal median removed and "
                        "the contrast normalised, as the engine prepares them (exact_motion.make_clip_instance): "
                        "weights for SUBTRACT_BACKGROUND auto = always (their metadata says so)")
    p.add_argument("--stream-clips", type=int, default=0, metavar="K",
                   help="with --clips: every K-th step trains on windows of stream worlds (survey imagery with "
                        "FEM targets, models.stream.StreamClips) prepared alike; 0: exact-motion clips only")
    p.add_argument("--relative", action="store_true",
                   help="weigh each pixel's error by 1 / (|target| + 0.5 px): a scale error costs as much at "
                        "1 px as at 8 px (the plain L1 is dominated by the large displacements)")
    args = p.parse_args(argv)
    import_checkout(REPO)
    import math

    import torch

    from riverflow.models import exact_motion
    from riverflow.models.dataset import collate
    from riverflow.models.loss import flow_error_sums, flow_metrics, sequence_loss
    from riverflow.models.training import GRAD_CLIP
    from riverflow.models.weights import BUNDLED_WEIGHTS, INPUT_MEDIAN_REMOVED, load_model, read_model_file, save_model

    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    init = args.init or BUNDLED_WEIGHTS
    model, metadata = load_model(init, device="cpu")
    n = int(metadata["sequence_length"])
    crops = [int(c) for c in args.crops.split(",")] if args.crops else [args.crop]

    def exact_batches(crop, index):
        # one loader per window size, each with its own seed (instances differ between sizes)
        data = exact_motion.ExactMotionDataset(args.steps * args.batch, size=crop, sequence_length=n,
                                               channels=model.config["in_channels"], seed=args.seed + 1000 * index,
                                               clips=args.clips)
        return iter(torch.utils.data.DataLoader(data, batch_size=args.batch, shuffle=False, collate_fn=collate,
                                                num_workers=args.workers))

    loaders = [exact_batches(c, i) for i, c in enumerate(crops)]
    stream = None
    if args.stream_every > 0:
        from riverflow.models.stream import StreamBatches, WorldChunks, stream_options

        chunks = WorldChunks(stream_options(patch_size=max(96, args.crop)), seed=args.seed, crop_size=args.crop)
        count = args.steps // args.stream_every
        stream = StreamBatches(chunks, args.batch, model.config["in_channels"], workers=args.workers).steps(0, count)
    clip_stream = None
    if args.stream_clips > 0:
        if not args.clips:
            p.error("--stream-clips needs --clips")
        from riverflow.models.stream import StreamClips, to_batch

        def clip_stream_batches():
            # one world's windows (StreamClips) cut into batches, worlds rendered in the loader's workers
            data = StreamClips(seed=args.seed, sequence_length=n, patch_size=args.crop)
            loader = torch.utils.data.DataLoader(data, batch_size=None, sampler=range(10 ** 9),
                                                 num_workers=args.workers)
            for world in loader:
                for first in range(0, world["frames"].shape[0] - args.batch + 1, args.batch):
                    sl = slice(first, first + args.batch)
                    yield to_batch(world["frames"][sl], world["flow"][sl], world["valid"][sl],
                                   model.config["in_channels"])

        clip_stream = clip_stream_batches()
    optimizer = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=1e-4)
    model.train()
    losses, began = [], time.time()
    _, _, meta = read_model_file(init)

    def save(path, step):
        model.eval()
        save_model(path, model, n, training_data=meta.get("training_data"), recipe=meta.get("recipe"),
                   metrics=meta.get("metrics"),
                   extra={"finetuned_from": os.path.basename(init),
                          "finetune": ("exact-motion clips, temporal median removed (models/exact_motion.py)"
                                       if args.clips else "exact motion (models/exact_motion.py)"),
                          "finetune_steps": step, "finetune_lr": args.lr, "finetune_seed": args.seed,
                          "finetune_loss": "relative" if args.relative else "sequence L1",
                          "finetune_crop": args.crops or args.crop, "finetune_stream_every": args.stream_every,
                          "finetune_stream_clips": args.stream_clips,
                          "finetune_loss_last100": sum(losses[-100:]) / max(1, len(losses[-100:])),
                          **({"input": INPUT_MEDIAN_REMOVED} if args.clips else {})})
        model.train()

    sums, exact_count = {}, 0
    for step in range(1, args.steps + 1):
        if clip_stream is not None and step % args.stream_clips == 0:
            batch = next(clip_stream)
        elif stream is not None and step % args.stream_every == 0:
            batch = next(stream)
        else:
            batch = next(loaders[exact_count % len(loaders)])
            exact_count += 1
        lr = args.lr * 0.5 * (1 + math.cos(math.pi * (step - 1) / args.steps))
        for group in optimizer.param_groups:
            group["lr"] = lr
        predictions = model(batch["frames"], iterations=12)
        if args.relative:
            weight = batch["valid"] / (torch.linalg.norm(batch["flow"], dim=1) + 0.5)
            count = 2 * batch["valid"].sum().clamp(min=1.0)
            loss = sum(0.8 ** (len(predictions) - 1 - i) * (weight.unsqueeze(1) * (pred - batch["flow"]).abs()).sum()
                       / count for i, pred in enumerate(predictions))
        else:
            loss = sequence_loss(predictions, batch["flow"], batch["valid"], 0.8)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), GRAD_CLIP)
        optimizer.step()
        losses.append(float(loss.detach()))
        e = flow_error_sums(predictions[-1].detach(), batch["flow"], batch["valid"])
        for k, v in e.items():
            sums[k] = sums.get(k, 0.0) + float(v)
        if step % 25 == 0:
            m = flow_metrics(sums)
            sums = {}
            print(f"step {step} loss {sum(losses[-25:]) / 25:.4f} epe {m['epe']:.3f} lr {lr:.2e} "
                  f"{(time.time() - began) / step:.2f} s/step", flush=True)
        if step % args.save_every == 0 and step < args.steps:
            save(f"{os.path.splitext(args.output)[0]}.step{step}.safetensors", step)
    save(args.output, args.steps)
    print(f"wrote {args.output} after {args.steps} steps in {time.time() - began:.0f} s")


if __name__ == "__main__":
    main()
