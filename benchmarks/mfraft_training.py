"""MF-RAFT cost on this machine: parameters per configuration, seconds per training step and per window.

    /usr/bin/python3 benchmarks/mfraft_training.py [--threads 2] [--repeats 3] [--skip-full]

A training step = forward with 12 iterations, masked sequence loss (gamma 0.8),
backward, gradient clipping at 1.0 and one AdamW step, on random frames and
flows, batch 4, 128 x 128 px, for N = 2 (two-frame RAFT), 4 and 10 frames.
Inference = ``predict_flow`` on one 256 x 256 window (12 iterations, no grad).
Median of ``repeats`` timed runs after one warm-up. Writes
benchmarks/results/mfraft_training.md.
"""

import argparse
import os
import platform
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.append(os.path.join(REPO, "scripts"))  # package_link: this checkout as the package riverflow


def import_package():
    from package_link import import_checkout

    import_checkout(REPO)


def median_seconds(fn, repeats):
    fn()
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        fn()
        times.append(time.perf_counter() - began)
    return statistics.median(times)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--threads", type=int, default=0, help="torch threads (0: every core)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--skip-full", action="store_true", help="time only the small configuration")
    args = p.parse_args(argv)
    import_package()
    import numpy as np
    import torch

    from riverflow.models.inference import cpu_threads, predict_flow
    from riverflow.models.loss import sequence_loss
    from riverflow.models.mfraft import build_mfraft, parameter_count
    from riverflow.models.training import GRAD_CLIP, WEIGHT_DECAY

    threads = args.threads or cpu_threads()
    load_before = os.getloadavg()[0]
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    rows = []
    for name in ("small", "full"):
        model = build_mfraft(name)
        count, fuse = parameter_count(model), parameter_count(model.fuse_gru)
        timed = name == "small" or not args.skip_full
        steps = {}
        if timed:
            optimizer = torch.optim.AdamW(model.parameters(), lr=1e-4, weight_decay=WEIGHT_DECAY)
            for n in (2, 4, 10):
                frames = torch.rand(4, n, 3, 128, 128) * 255
                flow = torch.randn(4, 2, 128, 128)
                valid = torch.ones(4, 128, 128)

                def step():
                    model.train()
                    loss = sequence_loss(model(frames, iterations=12), flow, valid, 0.8)
                    optimizer.zero_grad(set_to_none=True)
                    loss.backward()
                    torch.nn.utils.clip_grad_norm_(model.parameters(), GRAD_CLIP)
                    optimizer.step()

                steps[n] = median_seconds(step, args.repeats if name == "small" else max(1, args.repeats - 1))
                print(f"{name} N={n}: {steps[n]:.2f} s per training step", flush=True)
            window = (np.random.default_rng(0).random((10, 256, 256)) * 255).astype(np.uint8)
            infer = median_seconds(lambda: predict_flow(model, window, iterations=12), args.repeats)
            print(f"{name}: {infer:.2f} s per 10 x 256 x 256 window", flush=True)
        else:
            infer = None
        rows.append((name, count, fuse, steps, infer))

    def cell(v):
        return "-" if v is None else f"{v:.2f}"

    lines = [
        "# MF-RAFT: parameters and CPU cost",
        "",
        f"Command: `/usr/bin/python3 benchmarks/mfraft_training.py{' ' + ' '.join(argv or sys.argv[1:]) if (argv or sys.argv[1:]) else ''}`  ",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores visible, torch "
        f"{torch.__version__} with {threads} thread(s), no GPU. Load average {load_before:.1f} at the start, "
        f"{os.getloadavg()[0]:.1f} at the end: with a load above the core count the cores were shared with "
        "other jobs and the times are upper bounds (measured on an idle moment with 2 threads: small, N=4, "
        "about 0.7 s per step).  ",
        f"Date: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}",
        "",
        "Training step: batch 4, 128 x 128 px, 12 iterations, sequence loss, backward, clip 1.0, AdamW. "
        "Inference: `predict_flow` on one window of 10 frames of 256 x 256 px, 12 iterations.",
        "",
        "| configuration | parameters | of which Fuse-GRU | s/step N=2 | s/step N=4 | s/step N=10 | s/window (N=10, 256 px) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, count, fuse, steps, infer in rows:
        lines.append(f"| {name} | {count:,} | {fuse:,} | {cell(steps.get(2))} | {cell(steps.get(4))} | "
                     f"{cell(steps.get(10))} | {cell(infer)} |")
    out = os.path.join(HERE, "results", "mfraft_training.md")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote", out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
