"""Command line for MF-RAFT training, the same engine as riverflow:trainmodel.

    /usr/bin/python3 -m riverflow.models.train --train DIR[,DIR] --val DIR --output model.safetensors \\
        [--log log.csv] [--epochs 10] [--batch-size 4] [--config small] ...

    # on the synthetic stream (no files, no GDAL: models/stream.py), 4 worker processes making worlds
    python3 -m riverflow.models.train --stream --steps-per-epoch 200 --workers 4 --output model.safetensors

Data-parallel over several processes / GPUs / machines with torchrun, e.g.
two CPU processes on one machine (gloo)::

    /usr/bin/python3 -m torch.distributed.run --nproc_per_node 2 -m riverflow.models.train ...

(the ``riverflow`` package must be importable: run from the folder that
holds the plugin folder, or set PYTHONPATH). Where the launcher cannot run
(Debian's torch 2.x, built without libuv: models/README.md), start each rank
with RANK, LOCAL_RANK, WORLD_SIZE, LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT
and USE_LIBUV=0 set, the variables torchrun would give it. Only rank 0 writes files; every
rank prints ``rank <r> weights sha256 <digest>`` at the end, so that the
identity of the replicas can be checked.
"""

import argparse
import os
import sys

from ..engine.errors import Cancelled, RiverFlowError
from ..engine.progress import Progress, printing_progress


def parser():
    p = argparse.ArgumentParser(prog="python3 -m riverflow.models.train", description=__doc__.split("\n\n")[0])
    p.add_argument("--train", default="", help="training patch dataset folder(s), comma separated "
                   "(required unless --stream)")
    p.add_argument("--val", default="", help="validation patch dataset folder(s), comma separated")
    p.add_argument("--output", required=True, help="output weights file (.safetensors)")
    p.add_argument("--log", default=None, help="per-epoch CSV (default: <output stem>.log.csv); PNG beside it")
    p.add_argument("--epochs", type=int, default=10)
    p.add_argument("--batch-size", type=int, default=4, help="per process")
    p.add_argument("--lr", type=float, default=1e-4)
    p.add_argument("--lr-schedule", default="constant", choices=("constant", "cosine"),
                   help="constant (the paper's) or cosine decay to 1 %% of --lr at the last step")
    p.add_argument("--iterations", type=int, default=12)
    p.add_argument("--gamma", type=float, default=0.8)
    p.add_argument("--sequence-length", type=int, default=10)
    p.add_argument("--config", default="small",
                   help="MF-RAFT configuration: small, full, or a JSON file holding a configuration dict")
    p.add_argument("--device", default="auto", help="auto, cpu or cuda")
    p.add_argument("--init-model", default=None, help="weights to fine-tune (.safetensors)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--crop-size", type=int, default=None, help="train on random square crops of this many px")
    p.add_argument("--no-augment", action="store_true", help="switch domain randomisation off")
    p.add_argument("--steps-per-epoch", type=int, default=None, help="at most this many batches per epoch")
    p.add_argument("--no-resume", action="store_true", help="ignore an existing checkpoint and start over")
    p.add_argument("--workers", type=int, default=0, help="DataLoader worker processes per rank (with "
                   "--stream: the processes that generate the synthetic worlds)")
    s = p.add_argument_group("synthetic stream (models/stream.py)")
    s.add_argument("--stream", action="store_true", help="train on instances generated on the fly by the "
                   "synthetic engine (no GDAL, no files); --train is then ignored, --steps-per-epoch required")
    s.add_argument("--stream-patch-size", type=int, default=None, help="patch size of the stream's instances "
                   "(px, default 96, the bundled weights'); --crop-size crops them")
    s.add_argument("--stream-points", type=int, default=None,
                   help="target points per world (default 2; x 3 resolutions x 2 strides instances)")
    s.add_argument("--stream-presets", default=None, help="survey presets drawn from, comma separated "
                   "(default all five)")
    s.add_argument("--stream-val-instances", type=int, default=None,
                   help="instances of the stream's validation worlds when --val is empty (default 48; 0 = none)")
    p.add_argument("--precision", default="fp32", choices=("fp32", "bf16"),
                   help="bf16: forward pass under bf16 autocast (CUDA); loss, gradients and weights float32")
    p.add_argument("--checkpoint-format", default="exact", choices=("exact", "compact"),
                   help="compact: 24-bit weights and 8-bit AdamW moments (the full configuration's checkpoint "
                   "about 42 MiB instead of 100), the state rounded so at every epoch end: resuming stays exact")
    p.add_argument("--time-limit", type=float, default=None, help="seconds: stop after the last epoch that "
                   "ends inside the limit (checkpoint written; run the same command again to resume)")
    return p


def stream_argument(args):
    """The ``stream`` argument of :func:`..training.train` from the command line (None without --stream)."""
    if not args.stream:
        return None
    options = {"patch_size": args.stream_patch_size, "points": args.stream_points,
               "validation_instances": args.stream_val_instances}
    if args.stream_presets:
        options["presets"] = [x.strip() for x in args.stream_presets.split(",") if x.strip()]
    return {k: v for k, v in options.items() if v is not None}


def main(argv=None):
    p = parser()
    args = p.parse_args(argv)
    if not args.stream and not args.train.strip(" ,"):
        p.error("give --train patch dataset folder(s), or --stream")
    log = args.log or os.path.splitext(args.output)[0] + ".log.csv"
    rank = int(os.environ.get("RANK", "0"))
    progress = printing_progress() if rank == 0 else Progress()
    from .training import train
    from .training_recipe import TrainingRecipe

    config = args.config
    if config.lower().endswith(".json"):
        import json

        with open(config, encoding="utf-8") as f:
            config = json.load(f)
    try:
        recipe = TrainingRecipe(
            args.epochs, args.batch_size, lr=args.lr, iterations=args.iterations, gamma=args.gamma,
            sequence_length=args.sequence_length, config=config, device=args.device, init_model=args.init_model,
            seed=args.seed, crop_size=args.crop_size, augment=not args.no_augment,
            steps_per_epoch=args.steps_per_epoch, resume=not args.no_resume, workers=args.workers,
            lr_schedule=args.lr_schedule, stream=stream_argument(args), precision=args.precision,
            time_limit=args.time_limit, checkpoint_format=args.checkpoint_format)
        result = train(args.train, args.val, args.output, log, recipe=recipe, progress=progress)
    except (RiverFlowError, Cancelled) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"rank {result['rank']} weights sha256 {result['digest']}", flush=True)
    if rank == 0 and result.get("stopped"):
        print(f"stopped at the time limit after epoch {len(result['rows'])}; checkpoint {result['checkpoint']}",
              flush=True)
    elif rank == 0:
        print(f"wrote {result['output_model']} and {result['output_log']}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
