"""The CPU recipe that keeps improving (issue 21, item 3): stream training in the background, gated by the
held-out surveys.

    # train (resumable: run it again, with a higher --epochs to go on; nice it on a shared machine)
    OMP_NUM_THREADS=1 nohup nice -n 15 /usr/bin/python3 scripts/train_stream_cpu.py train \
        [--epochs 20] [--steps-per-epoch 40] [--time-limit 3300] > stream_cpu.out 2>&1 &
    # gate: the held-out evaluation of the candidate and of the bundled weights; the candidate replaces
    # models/mfraft_bundled.safetensors ONLY if it wins there (never on the validation loss)
    OMP_NUM_THREADS=1 nice -n 15 /usr/bin/python3 scripts/train_stream_cpu.py gate

``train``: ``models.training.train`` on the synthetic stream (models/stream.py; new worlds every batch, one
DataLoader worker making them beside the training process, one torch thread), fine-tuning the bundled
weights (configuration ``small``, SEQUENCE_LENGTH 6, 64 px crops of 96 px instances, batch 4, AdamW from
LEARNING_RATE along half a cosine over the planned steps), validation on the stream's own validation worlds.
The run folder is models/training_runs/stream_cpu/ (git-ignored); the checkpoint after every epoch makes it
resumable across sessions, bit for bit.

``gate``: ``benchmarks/bench_heldout.py`` with ``--weights`` for the bundled weights (cached outputs) and for
the candidate, MF-RAFT at the plugin's defaults (4 orientation passes); the table (per preset and stride,
EPE_phys against the truth) goes to benchmarks/results/heldout_stream_gate.md. The candidate WINS when its
mean EPE_phys over the cases is lower and it is lower in at least WIN_CASES of them; only then is it copied
to models/mfraft_bundled.safetensors (with its recipe and the gate's table in the metadata).
"""

import argparse
import json
import os
import shutil
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(REPO, "benchmarks"))
import train_bundled_weights as recipe  # noqa: E402

RUN = os.path.join(REPO, "models", "training_runs", "stream_cpu")
CANDIDATE = os.path.join(RUN, "mfraft_stream.safetensors")
BUNDLED = os.path.join(REPO, "models", "mfraft_bundled.safetensors")
GATE_TABLE = os.path.join(REPO, "benchmarks", "results", "heldout_stream_gate.md")
LEARNING_RATE = 5e-5
#: the candidate must be better in at least this many of the 10 preset / stride cases (and on average)
WIN_CASES = 6


def log(msg):
    print(time.strftime("%H:%M:%S", time.gmtime()), msg, flush=True)


def train(args):
    recipe.import_package()
    import torch

    torch.set_num_threads(1)
    from riverflow.engine.progress import Progress
    from riverflow.models.training import train as train_model

    os.makedirs(RUN, exist_ok=True)
    began = time.time()

    def every_tenth(percent, message):
        if message and "batch" in message:
            b = int(message.split("batch ")[1].split("/")[0])
            if b % 10 == 0:
                log(f"{message} ({time.time() - began:.0f} s)")

    result = train_model("", "", CANDIDATE, os.path.join(RUN, "log.csv"), args.epochs, 4, lr=args.lr,
                         iterations=12, gamma=0.8, sequence_length=recipe.SEQUENCE_LENGTH, config="small",
                         device="cpu", init_model=BUNDLED, seed=args.seed, crop_size=recipe.CROP_SIZE,
                         augment=True, steps_per_epoch=args.steps_per_epoch, resume=True, workers=args.workers,
                         lr_schedule="cosine", stream={"validation_instances": 48},
                         time_limit=args.time_limit, progress=Progress(every_tenth, None, log))
    log(f"{'stopped at the time limit' if result['stopped'] else 'done'}: {len(result['rows'])} epochs, "
        f"last row {result['rows'][-1] if result['rows'] else None}")


def heldout_rows(weights):
    """Held-out rows of MF-RAFT (4 passes) with ``weights``, from bench_heldout (cached outputs reused)."""
    import bench_heldout

    out = os.path.join(RUN, f"heldout_{os.path.basename(weights)}.md")
    bench_heldout.WEIGHTS_IN_USE.clear()
    bench_heldout.main(["--weights", weights, "--methods", "MF-RAFT", "--output", out])
    path = os.path.join(bench_heldout.WORK, f"results_{bench_heldout.digest(weights)}.json")
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def gate(args):
    weights = args.weights or CANDIDATE
    if not os.path.isfile(weights):
        log(f"no candidate {weights}: train first")
        return 1
    os.makedirs(RUN, exist_ok=True)
    snapshot = os.path.join(RUN, "bundled_before_gate.safetensors")
    shutil.copyfile(BUNDLED, snapshot)  # the evaluation must not see a file that changes under it
    base = {(r["preset"], r["stride"]): r for r in heldout_rows(snapshot)}
    cand = {(r["preset"], r["stride"]): r for r in heldout_rows(weights)}
    keys = [k for k in base if k in cand]
    better = sum(cand[k]["truth"]["epe_ms"] < base[k]["truth"]["epe_ms"] for k in keys)
    mean_b = sum(base[k]["truth"]["epe_ms"] for k in keys) / len(keys)
    mean_c = sum(cand[k]["truth"]["epe_ms"] for k in keys) / len(keys)
    wins = better >= WIN_CASES and mean_c < mean_b
    from riverflow.models.weights import read_model_file

    _, _, meta = read_model_file(weights)
    rows = json.loads(meta.get("checkpoint_rows") or "[]")
    shown = {k: meta["recipe"].get(k) for k in ("lr", "lr_schedule", "epochs", "steps_per_epoch", "batch_size",
                                                 "crop_size", "init_model", "data")}
    last = rows[-1] if rows else meta.get("metrics")
    lines = ["# Held-out gate of the stream-trained weights (scripts/train_stream_cpu.py gate)", "",
             f"Date: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}. Candidate: "
             f"`{os.path.relpath(weights, REPO)}` (recipe: {json.dumps(shown)}; {len(rows) or 'all'} epochs done; "
             f"last epoch {json.dumps(last)}). Bundled: `models/mfraft_bundled.safetensors` as committed.", "",
             "MF-RAFT at the plugin's defaults (4 orientation passes, 128 px tiles), seed-301 held-out surveys of "
             "every preset (benchmarks/bench_heldout.py), EPE_phys (m/s) against the TRUE field, mean over the "
             "water cells the camera sees; along-flow speed ratio in brackets.", "",
             "| preset | stride | bundled | candidate | change |", "|---|---|---|---|---|"]
    for k in keys:
        b, c = base[k]["truth"], cand[k]["truth"]
        lines.append(f"| {k[0]} | {k[1]} | {b['epe_ms']:.4f} ({b['along']:.3f}) | {c['epe_ms']:.4f} "
                     f"({c['along']:.3f}) | {100 * (c['epe_ms'] / b['epe_ms'] - 1):+.1f} % |")
    lines += ["", f"Mean over the {len(keys)} cases: bundled {mean_b:.4f}, candidate {mean_c:.4f} m/s; the candidate "
              f"is lower in {better} of {len(keys)}. Rule: it replaces the bundled weights only if it is lower on "
              f"average AND in at least {WIN_CASES} cases. **Decision: "
              + (("the candidate wins" + (" (dry run: not copied)" if args.dry_run else " and is now bundled") + ".**")
                 if wins else "the bundled weights stay.**"), ""]
    with open(GATE_TABLE, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))
    log(f"wrote {GATE_TABLE}: {'WIN' if wins else 'no win'} ({better}/{len(keys)}, {mean_c:.4f} vs {mean_b:.4f})")
    if wins and not args.dry_run:
        recipe.import_package()
        from riverflow.models.weights import load_model, save_model

        model, meta = load_model(weights)
        _, before = load_model(snapshot)
        recipe_meta = dict(meta["recipe"], gate={"table": os.path.relpath(GATE_TABLE, REPO), "better": better,
                                                 "cases": len(keys), "mean_bundled": mean_b,
                                                 "mean_candidate": mean_c},
                           fine_tuned_from={"recipe": before["recipe"], "metrics": before["metrics"]})
        # the weights they were fine-tuned from keep their data description (surveys, patch size: the
        # velocity step sizes its tiles from it), the stream run is added to it
        data = dict(before["training_data"], stream_fine_tuning=meta["training_data"])
        metrics = meta["metrics"] or {k: v for k, v in (rows[-1] if rows else {}).items()}
        save_model(BUNDLED, model, meta["sequence_length"], training_data=data, recipe=recipe_meta,
                   metrics=metrics)
        log(f"{BUNDLED} replaced")
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("stage", choices=("train", "gate"))
    p.add_argument("--epochs", type=int, default=20)
    p.add_argument("--steps-per-epoch", type=int, default=40)
    p.add_argument("--lr", type=float, default=LEARNING_RATE)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--time-limit", type=float, default=None, help="seconds for this invocation")
    p.add_argument("--weights", default=None, help="gate these weights instead of the run's candidate")
    p.add_argument("--dry-run", action="store_true", help="gate: write the table, never replace the weights")
    args = p.parse_args(argv)
    return train(args) if args.stage == "train" else gate(args)


if __name__ == "__main__":
    sys.exit(main())
