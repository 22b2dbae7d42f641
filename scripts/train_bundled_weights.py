"""Reproducible recipe of the bundled MF-RAFT weights (issue 5, item 4).

One command, run from anywhere (QGIS is not needed; /usr/bin/python3 has torch, OpenCV, GDAL)::

    /usr/bin/python3 scripts/train_bundled_weights.py [--epochs 36] [--steps-per-epoch 150]

Stages, each skipping the work whose outputs already exist (a stopped run is
simply started again; training resumes from its per-epoch checkpoint):

a. ``surveys``: ``engine.synthetic.survey.create_survey`` for EVERY preset, with
   training seeds (TRAIN_SEEDS) and validation seeds (VAL_SEEDS), small clips
   (640 x 480 px, 1.2 s at 30 fps; the ``small`` preset at its own 256 x 160 px,
   2.4 s at 10 fps) and domain randomisation drawn per survey from the seed
   (:func:`randomisation`): texture style, tracer density / contrast / size,
   flow direction (reach axis azimuth), lighting (illumination change, cloud
   shadows, glints, vignetting, water colour, bed visibility), sensor noise,
   optical blur, JPEG round trip and the ground sampling distance (scale).
b. ``chain``: each survey through the plugin's own engine: ``georeference_video``
   (video + gcps.points + camera.json + water level of survey.json -> gray frame
   stack on the survey's recommended grid), the FEM mesh (mesh.slf, read with
   ``engine.mesh_formats.read_selafin``) rasterised on the frame-stack grid with
   ``engine.reference_flow.velocity_output.write_mesh_velocity_raster`` (the paper
   supervises with the FEM field, model error included; ``true_velocity.tif`` is
   kept for evaluation), and ``engine.patches.extract.extract_patches`` (zone =
   water polygon of areas.gpkg, exclude = boulders; three resolutions around the
   stack resolution; two strides; SEQUENCE_LENGTH frames of PATCH_SIZE px;
   ``survey_id`` = the survey folder name).
c. ``train``: ``models.training.train`` of the ``small`` configuration, MF-RAFT with
   SEQUENCE_LENGTH frames and the two-frame ablation (sequence length 2, the
   same instances, epochs, steps, batch and seed), both at once, one CPU thread
   each (``--sequential`` trains them one after the other with every core); AdamW at
   LEARNING_RATE 4e-4 on random CROP_SIZE 64 px crops, batch 4, 36 epochs x 150 steps
   (the bundled run: about 1 h on the shared 2-core CPU; stage c2 about 45 min more).
c2. ``anneal``: each variant trained on from its stage-c weights (``init_model``) for
   ANNEAL_EPOCHS x the same steps, the learning rate falling from ANNEAL_LR along half a
   cosine to 1 % of it (``lr_schedule="cosine"``), again both variants at once with
   the same data, batch, steps and seed; the stage-c constant rate leaves the
   validation EPE jumping by +-0.05 px from epoch to epoch, the decay settles it.
c3. ``refine`` (only with ``--stage refine``; tried, NOT bundled): extra instances at
   FINE_STRIDES (1-2 px and sub-pixel steps) from the same training surveys and stacks, then a
   second cosine cycle of REFINE_EPOCHS from REFINE_LR on the c2 weights with the old and new
   instances; the outcome is in models/README.md ("Stage c3").
d. ``bundle``: copies the final weights of stages c / c2 (c2's where they exist) to
   ``models/mfraft_bundled.safetensors`` and ``models/raft2_baseline.safetensors``, adding the recipe metadata, and
   checks that both load with ``models.weights.load_model``.

On a machine with a CUDA GPU (and GDAL, which the data chain needs) the same recipe
runs there with ``--device cuda --workers 4 --jobs $(nproc)``; ``--config full``
trains the paper-size network; ``--work DIR`` keeps such runs apart from the CPU
one. The bundled weights used the defaults (cpu, small, one data job).

Validation surveys use seeds never used for training; the held-out benchmark
(benchmarks/bench_heldout.py) uses a third set of seeds (HELDOUT_SEEDS there).
Generated data goes to ``models/training_runs/bundled/`` (git-ignored).
"""

import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
WORK = os.path.join(REPO, "models", "training_runs", "bundled")

PRESETS = ("calm", "moderate", "fast", "low_texture", "small")  # engine.synthetic.presets.TRAINING_PRESETS
TRAIN_SEEDS = (101, 102, 103, 104, 105, 106)
VAL_SEEDS = (201,)
SEQUENCE_LENGTH = 6
PATCH_SIZE = 96
#: patch ground resolutions as factors of the frame-stack resolution
RESOLUTION_FACTORS = (0.85, 1.0, 1.2)
#: frame strides of the instances (the ``small`` preset, at 10 fps, uses SMALL_STRIDES)
STRIDES = (3, 5)
SMALL_STRIDES = (1, 3)
POINTS_TRAIN = 30
POINTS_VAL = 5
#: clip size of the big presets (the ``small`` preset keeps its 256 x 160 px)
CLIP = {"image_width": 640, "image_height": 480, "duration": 1.2}
SMALL_CLIP = {"duration": 2.4}
#: GSD range of the big presets at 640 px (their 1920 px default is 0.015-0.018 m/px)
GSD_RANGE = (0.028, 0.038)
CONFIG = "small"
#: where training runs (--device): the bundled weights were trained on "cpu"
DEVICE = "cpu"
#: DataLoader worker processes (--workers): 0 = augment in the training process (the CPU recipe)
WORKERS = 0
#: AdamW learning rate. The paper's 1e-4 (section 3.1, 100 epochs on H100s) left the network at the
#: zero-flow predictor after 200 steps of this CPU budget (validation EPE 1.99 px = the mean target
#: magnitude); RAFT's own 4e-4 (with clipping at 1.0) is used for a budget of about a thousand steps.
LEARNING_RATE = 4e-4
#: random square crops (px) of the PATCH_SIZE patches for training, centre crops for validation:
#: 64 px is the least the small configuration takes (4 correlation levels) and halves the step time
CROP_SIZE = 64
#: stage c2: epochs and initial learning rate of the cosine annealing from the stage-c weights
ANNEAL_EPOCHS = 30
ANNEAL_LR = 2e-4
#: stage c3: extra training instances at shorter strides (1-2 px and sub-pixel steps, where the
#: c2 weights read about 7 % low), extracted from the SAME training surveys and stacks
FINE_STRIDES = (1, 2)
FINE_STRIDES_SMALL = (2,)
#: stage c3: epochs and initial learning rate of the second cosine cycle from the c2 weights
REFINE_EPOCHS = 40
REFINE_LR = 1e-4


def import_package():
    """Import the plugin folder as ``riverflow`` whatever the checkout is called."""
    from package_link import import_checkout

    return import_checkout(REPO)


def randomisation(preset, seed):
    """Domain-randomisation overrides of ``create_survey`` for one training / validation survey.

    The draws live in the engine (``engine.synthetic.presets.training_randomisation``), shared with
    the on-the-fly stream (models/stream.py); they are the ones the bundled weights were trained on.
    """
    from riverflow.engine.synthetic.presets import training_randomisation

    return training_randomisation(preset, seed)


def survey_list():
    out = []
    for split, seeds in (("train", TRAIN_SEEDS), ("val", VAL_SEEDS)):
        for preset in PRESETS:
            for seed in seeds:
                out.append((split, preset, seed, f"{split}_{preset}_{seed}"))
    return out


def log(msg):
    print(time.strftime("%H:%M:%S", time.gmtime()), msg, flush=True)


# ------------------------------------------------------------------ stage a
def make_survey(preset, seed, folder, overrides):
    from riverflow.engine.synthetic.survey import create_survey

    from riverflow.engine.errors import RiverFlowError

    if os.path.exists(os.path.join(folder, "survey.json")):
        return False
    overrides = dict(overrides)
    for _ in range(4):
        try:
            create_survey(folder, preset, seed, **overrides)
            return True
        except RiverFlowError as err:
            # a wide river at a fine GSD leaves too few bank GCPs in view: widen the view, deterministically
            if "GCP markers" not in str(err) or "gsd" not in overrides:
                raise
            overrides["gsd"] = round(overrides["gsd"] * 1.12, 4)
            log(f"{os.path.basename(folder)}: {err} Retrying with gsd {overrides['gsd']}.")
    raise RiverFlowError(f"No GSD gave enough GCPs for {folder}.")


# ------------------------------------------------------------------ stage b
def read_areas(areas_path):
    """(water polygon WKTs, boulder polygon WKTs) of a survey's areas.gpkg."""
    from osgeo import ogr

    ogr.UseExceptions()
    ds = ogr.Open(areas_path)
    water = [f.GetGeometryRef().ExportToWkt() for f in ds.GetLayerByName("water")]
    boulders = [f.GetGeometryRef().ExportToWkt() for f in ds.GetLayerByName("boulders")]
    return water, boulders


def georeference(survey_dir, stack_path, grayscale=True, duration_frames=None):
    """The survey video through ``engine.georeference.run.georeference_video`` on its recommended grid."""
    from riverflow.engine.georeference.run import georeference_video

    with open(os.path.join(survey_dir, "survey.json"), encoding="utf-8") as f:
        s = json.load(f)
    water, _ = read_areas(os.path.join(survey_dir, "areas.gpkg"))
    from osgeo import ogr

    rings = []
    for wkt in water:
        g = ogr.CreateGeometryFromWkt(wkt)
        ring = g.GetGeometryRef(0)
        rings.append([[ring.GetX(i), ring.GetY(i)] for i in range(ring.GetPointCount())])
    import numpy as np

    return georeference_video(os.path.join(survey_dir, "video.mp4"), os.path.join(survey_dir, "gcps.points"),
                              stack_path, camera_path=os.path.join(survey_dir, "camera.json"),
                              water_level=s["water_level"], resolution=s["recommended_resolution"],
                              extent=tuple(s["recommended_extent"]), grayscale=grayscale,
                              water_polygons=[np.asarray(r) for r in rings],
                              end_frame=-1 if duration_frames is None else duration_frames - 1)


def fem_raster(survey_dir, stack_path, out_path):
    """mesh.slf rasterised on the frame-stack grid, masked to the water polygon."""
    from riverflow.engine.geotiff import read_grid
    from riverflow.engine.mesh_formats import read_selafin
    from riverflow.engine.reference_flow.velocity_output import write_mesh_velocity_raster

    mesh = read_selafin(os.path.join(survey_dir, "mesh.slf"))
    water, _ = read_areas(os.path.join(survey_dir, "areas.gpkg"))
    grid = read_grid(stack_path)
    write_mesh_velocity_raster(out_path, grid, mesh.nodes, mesh.triangles, mesh.variables["VELOCITY U"][0],
                               mesh.variables["VELOCITY V"][0], mask_polygons=water,
                               metadata={"RIVERFLOW_SOURCE": "FEM mesh.slf of " + os.path.basename(survey_dir)})


def patches(survey_dir, stack_path, fem_path, out_dir, preset, seed, points, survey_id, fine=False):
    """``fine``: the stage-c3 instances (FINE_STRIDES; other sampling points than stage b's)."""
    from riverflow.engine.geotiff import read_grid
    from riverflow.engine.patches.extract import extract_patches

    water, boulders = read_areas(os.path.join(survey_dir, "areas.gpkg"))
    res = read_grid(stack_path).res
    resolutions = tuple(round(res * f, 5) for f in RESOLUTION_FACTORS)
    if fine:
        strides, seed = (FINE_STRIDES_SMALL if preset == "small" else FINE_STRIDES), seed + 1000
    else:
        strides = SMALL_STRIDES if preset == "small" else STRIDES
    return extract_patches(stack_path, fem_path, water, exclude=boulders or None, points=points,
                           resolutions=resolutions, strides=strides, sequence_length=SEQUENCE_LENGTH,
                           patch_size=PATCH_SIZE, rotate=True, seed=seed, survey_id=survey_id, output_dir=out_dir)


def build_data(with_fine=False, jobs=1):
    """Stages a and b; ``with_fine`` also extracts the stage-c3 instances (FINE_STRIDES).
    ``jobs``: surveys built at once in worker processes (each survey is independent)."""
    import_package()
    os.makedirs(WORK, exist_ok=True)
    for d in ("surveys", "stacks", "fem", os.path.join("patches", "train"), os.path.join("patches", "val")) + \
            ((os.path.join("patches", "train_fine"),) if with_fine else ()):
        os.makedirs(os.path.join(WORK, d), exist_ok=True)
    items = [(item, with_fine) for item in survey_list()]
    if jobs > 1:
        import multiprocessing

        # fork: the workers inherit the package path set up by import_package
        with multiprocessing.get_context("fork").Pool(jobs) as pool:
            for line in pool.imap_unordered(_build_survey, items):
                log(line)
    else:
        for item in items:
            log(_build_survey(item))
    with open(os.path.join(WORK, "surveys.json"), "w", encoding="utf-8") as f:
        json.dump([{"split": sp, "preset": p, "seed": s, "name": n, "overrides": randomisation(p, s),
                    "gsd_used": _survey_gsd(n)} for sp, p, s, n in survey_list()], f, indent=1)


def _build_survey(item):
    """One survey through stages a and b; returns its log line."""
    (split, preset, seed, name), with_fine = item
    began = time.time()
    sdir = os.path.join(WORK, "surveys", name)
    stack = os.path.join(WORK, "stacks", name + ".tif")
    fem = os.path.join(WORK, "fem", name + ".tif")
    pdir = os.path.join(WORK, "patches", split, name)
    did = []
    if make_survey(preset, seed, sdir, randomisation(preset, seed)):
        did.append("survey")
    if not os.path.exists(stack):
        georeference(sdir, stack)
        did.append("georeference")
    if not os.path.exists(fem):
        fem_raster(sdir, stack, fem)
        did.append("fem raster")
    if not os.path.exists(os.path.join(pdir, "dataset.json")):
        r = patches(sdir, stack, fem, pdir, preset, seed, POINTS_TRAIN if split == "train" else POINTS_VAL, name)
        did.append(f"{len(r.rows)} patches")
    fine_dir = os.path.join(WORK, "patches", "train_fine", name)
    if with_fine and split == "train" and not os.path.exists(os.path.join(fine_dir, "dataset.json")):
        r = patches(sdir, stack, fem, fine_dir, preset, seed, POINTS_TRAIN, name, fine=True)
        did.append(f"{len(r.rows)} stage-c3 patches")
    return f"{name}: {', '.join(did) or 'all done before'} ({time.time() - began:.0f} s)"


def _survey_gsd(name):
    with open(os.path.join(WORK, "surveys", name, "survey.json"), encoding="utf-8") as f:
        return json.load(f)["parameters"]["gsd"]


def dataset_dirs(split, fine=False):
    """Comma-separated patch folders of a split; ``fine`` adds the stage-c3 instances to the training set."""
    dirs = [os.path.join(WORK, "patches", split, n) for sp, _, _, n in survey_list() if sp == split]
    if fine and split == "train":
        dirs += [os.path.join(WORK, "patches", "train_fine", n) for sp, _, _, n in survey_list() if sp == split]
    return ",".join(dirs)


# ------------------------------------------------------------------ stage c
def variants():
    return {"mfraft": SEQUENCE_LENGTH, "raft2": 2}


#: training stages in order: name -> (run-folder suffix, stage whose weights it starts from)
STAGES = {"train": ("", None), "anneal": ("_anneal", "train"), "refine": ("_refine", "anneal")}
#: the stages behind the bundled weights ("refine", stage c3, was tried and not bundled: models/README.md)
BUNDLED_STAGES = ("train", "anneal")


def run_dir(variant, stage="train"):
    return os.path.join(WORK, "runs", variant + STAGES[stage][0])


def train_one(variant, epochs, steps, batch, threads, seed, lr=LEARNING_RATE, crop=CROP_SIZE, stage="train"):
    """Train one variant in this process (called through a subprocess by :func:`train_all`).

    ``stage`` "anneal" (c2) or "refine" (c3): from the previous stage's weights with the cosine
    schedule; "refine" also reads the FINE_STRIDES instances.
    """
    import_package()
    import torch

    if threads:
        torch.set_num_threads(threads)
        _set = torch.set_num_threads
        # models.inference.select_device sets every core; keep the thread share of this process
        torch.set_num_threads = lambda n: _set(min(int(n), threads))
    from riverflow.engine.progress import Progress
    from riverflow.models.training import train

    began = time.time()
    seen = set()

    def every_tenth_batch(percent, message):
        # "epoch e/E batch b/B": one line every 10 batches with the wall time, for the step-time log
        if message and "batch" in message and message not in seen:
            seen.add(message)
            b = int(message.split("batch ")[1].split("/")[0])
            if b % 10 == 0:
                log(f"{variant} {message} ({time.time() - began:.0f} s since start)")

    progress = Progress(every_tenth_batch, None, log)

    out = os.path.join(run_dir(variant, stage), f"{variant}.safetensors")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    parent = STAGES[stage][1]
    init = os.path.join(run_dir(variant, parent), f"{variant}.safetensors") if parent else None
    result = train(dataset_dirs("train", fine=(stage == "refine")), dataset_dirs("val"), out,
                   os.path.join(run_dir(variant, stage), "log.csv"),
                   epochs, batch, lr=lr, iterations=12, gamma=0.8, sequence_length=variants()[variant],
                   # every stage draws other batches and augmentations than the one before (seed + k)
                   config=CONFIG, device=DEVICE, seed=seed + list(STAGES).index(stage), progress=progress,
                   augment=True, steps_per_epoch=steps, resume=True, crop_size=crop or None, init_model=init,
                   workers=WORKERS,
                   lr_schedule="constant" if stage == "train" else "cosine")
    log(f"{variant}: {result['metrics']}")


def train_all(args, stage="train"):
    procs = []
    names = list(variants())
    if args.only:
        names = [args.only]
    epochs, lr = {"train": (args.epochs, args.lr), "anneal": (args.anneal_epochs, args.anneal_lr),
                  "refine": (args.refine_epochs, args.refine_lr)}[stage]
    for variant in names:
        out = os.path.join(run_dir(variant, stage), f"{variant}.safetensors")
        if os.path.exists(out) and not args.more:
            log(f"{variant}: {out} exists, training skipped")
            continue
        cmd = [sys.executable, os.path.abspath(__file__), "--train-one", variant, "--epochs", str(epochs),
               "--steps-per-epoch", str(args.steps_per_epoch), "--batch-size", str(args.batch_size),
               "--seed", str(args.seed), "--threads", "0" if args.sequential else "1", "--lr", str(lr),
               "--crop-size", str(args.crop_size), "--train-stage", stage, "--work", WORK, "--config", CONFIG,
               "--device", DEVICE, "--workers", str(WORKERS)]
        os.makedirs(run_dir(variant, stage), exist_ok=True)
        logf = open(os.path.join(run_dir(variant, stage), "train.out"), "a", encoding="utf-8")
        p = subprocess.Popen(cmd, stdout=logf, stderr=subprocess.STDOUT)
        log(f"{variant}: training started (pid {p.pid}), log {logf.name}")
        if args.sequential:
            p.wait()
        else:
            procs.append(p)
    for p in procs:
        p.wait()
    return all(p.returncode == 0 for p in procs)


# ------------------------------------------------------------------ stage d
def bundle():
    import_package()
    from riverflow.models.weights import load_model, read_model_file, save_model
    from riverflow.models.mfraft import MFRAFT

    targets = {"mfraft": os.path.join(REPO, "models", "mfraft_bundled.safetensors"),
               "raft2": os.path.join(REPO, "models", "raft2_baseline.safetensors")}
    with open(os.path.join(WORK, "surveys.json"), encoding="utf-8") as f:
        surveys = json.load(f)
    for variant, dst in targets.items():
        # the stages that ran, in order (a later stage exists only on top of the one before)
        stages = [run_dir(variant, st) for st in BUNDLED_STAGES
                  if os.path.exists(os.path.join(run_dir(variant, st), f"{variant}.safetensors"))]
        if not stages:
            log(f"{variant}: no trained weights under {WORK}/runs, not bundled")
            continue
        src = os.path.join(stages[-1], f"{variant}.safetensors")
        state, _, meta = read_model_file(src)
        model = MFRAFT(meta["config"])
        model.load_state_dict(state)
        data = dict(meta["training_data"])
        data["surveys"] = surveys
        data["patches"] = {"sequence_length": SEQUENCE_LENGTH, "patch_size": PATCH_SIZE,
                           "resolution_factors": list(RESOLUTION_FACTORS), "strides": list(STRIDES),
                           "strides_small_preset": list(SMALL_STRIDES), "points_train": POINTS_TRAIN,
                           "points_val": POINTS_VAL, "reference": "FEM mesh.slf rasterised on the stack grid"}
        recipe = dict(meta["recipe"])
        recipe["command"] = "/usr/bin/python3 scripts/train_bundled_weights.py"
        recipe["script"] = "scripts/train_bundled_weights.py"
        recipe["variant"] = variant
        recipe["hardware"] = HARDWARE.get(DEVICE, DEVICE)
        # every stage's recipe and per-epoch log, oldest first (stage c, c2 annealing, c3 refinement)
        recipe["stages"] = []
        wall = 0.0
        for folder in stages:
            _, _, stage_meta = read_model_file(os.path.join(folder, f"{variant}.safetensors"))
            with open(os.path.join(folder, "log.csv"), encoding="utf-8") as f:
                rows = f.read().strip().splitlines()
            seconds = sum(float(r.split(",")[-1]) for r in rows[1:])
            wall += seconds
            recipe["stages"].append({"folder": os.path.relpath(folder, WORK), "recipe": stage_meta["recipe"],
                                     "epochs": len(rows) - 1, "wall_seconds": round(seconds, 1),
                                     "metrics": stage_meta["metrics"]})
        recipe["wall_seconds"] = round(wall, 1)
        save_model(dst, model, meta["sequence_length"], training_data=data, recipe=recipe, metrics=meta["metrics"])
        m, md = load_model(dst)
        log(f"{variant}: {dst} ({os.path.getsize(dst) / 1e6:.1f} MB), loads: configuration {md['config_name']}, "
            f"sequence length {md['sequence_length']}, metrics {md['metrics']}")


#: recipe metadata: what --device means
HARDWARE = {"cpu": "2-core CPU shared with other jobs, no GPU", "cuda": "one CUDA GPU",
            "auto": "CUDA GPU if seen, else CPU"}


def main(argv=None):
    global WORK, CONFIG, DEVICE, WORKERS
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--stage", default="all", choices=("all", "data", "train", "anneal", "refine", "bundle"))
    p.add_argument("--epochs", type=int, default=36)
    p.add_argument("--steps-per-epoch", type=int, default=150)
    p.add_argument("--batch-size", type=int, default=4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--lr", type=float, default=LEARNING_RATE)
    p.add_argument("--crop-size", type=int, default=CROP_SIZE, help="0 = whole patches")
    p.add_argument("--sequential", action="store_true", help="train the variants one after the other")
    p.add_argument("--only", choices=tuple(variants()), default=None)
    p.add_argument("--anneal-epochs", type=int, default=ANNEAL_EPOCHS)
    p.add_argument("--anneal-lr", type=float, default=ANNEAL_LR)
    p.add_argument("--refine-epochs", type=int, default=REFINE_EPOCHS)
    p.add_argument("--refine-lr", type=float, default=REFINE_LR)
    p.add_argument("--train-stage", default="train", choices=tuple(STAGES), help=argparse.SUPPRESS)
    p.add_argument("--more", action="store_true", help="train on (raised --epochs) although weights exist")
    p.add_argument("--train-one", default=None, help=argparse.SUPPRESS)
    p.add_argument("--threads", type=int, default=0, help=argparse.SUPPRESS)
    p.add_argument("--work", default=WORK, help="folder of the generated data and runs (default %(default)s)")
    p.add_argument("--config", default=CONFIG, choices=("small", "full"),
                   help="MF-RAFT configuration (models/README.md; the bundled weights: small)")
    p.add_argument("--device", default=DEVICE, choices=tuple(HARDWARE), help="the bundled weights: cpu")
    p.add_argument("--workers", type=int, default=WORKERS, help="DataLoader worker processes")
    p.add_argument("--jobs", type=int, default=1, help="surveys built at once in stage a/b")
    args = p.parse_args(argv)
    WORK, CONFIG, DEVICE, WORKERS = os.path.abspath(args.work), args.config, args.device, args.workers
    if args.train_one:
        train_one(args.train_one, args.epochs, args.steps_per_epoch, args.batch_size, args.threads, args.seed,
                  args.lr, args.crop_size, stage=args.train_stage)
        return 0
    if args.stage in ("all", "data"):
        build_data(jobs=args.jobs)
    if args.stage in ("all", "train"):
        if not train_all(args):
            return 1
    if args.stage in ("all", "anneal") and not train_all(args, "anneal"):
        return 1
    # stage c3 runs only when asked for: its weights were not better (models/README.md)
    if args.stage == "refine":
        build_data(with_fine=True, jobs=args.jobs)
        if not train_all(args, "refine"):
            return 1
    if args.stage in ("all", "bundle"):
        bundle()
    return 0


if __name__ == "__main__":
    sys.exit(main())
