"""MF-RAFT training (models/training.py, models/dataset.py), torchrun and riverflow:trainmodel."""

import json
import os
import re
import socket
import subprocess

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from conftest import PKGROOT  # noqa: E402
from mfraft_fixtures import TINY_CONFIG, one_thread, translating_texture, write_translation_dataset  # noqa: E402,F401 (one_thread: autouse)
from riverflow.engine.errors import Cancelled, RiverFlowError  # noqa: E402
from riverflow.engine.progress import Progress  # noqa: E402
from riverflow.models.dataset import PatchDataset, apply_symmetry, fit_sequence  # noqa: E402
from riverflow.models.training import (LOG_COLUMNS, checkpoint_path, learning_rate_at, read_log,  # noqa: E402
                                       state_digest, train)
from riverflow.models.weights import load_model  # noqa: E402

SHIFTS = [(1.5, 0.5), (-1.0, 2.0), (0.3, -1.2), (2.0, 1.0)]
FAST = dict(lr=1e-3, iterations=3, sequence_length=3, augment=False, config=TINY_CONFIG)



@pytest.fixture(scope="module")
def datasets(tmp_path_factory):
    root = tmp_path_factory.mktemp("patches")
    train_dir = write_translation_dataset(root / "train", SHIFTS, n_frames=3, size=32, survey="s1")
    val_dir = write_translation_dataset(root / "val", [(1.0, 1.0), (-0.5, 0.7)], n_frames=3, size=32,
                                        survey="s2", seed=50, valid_rows=slice(4, 28))
    return train_dir, val_dir


@pytest.fixture(scope="module")
def datasets64(tmp_path_factory):
    """64 px patches: the smallest the 'small' configuration (4 correlation levels) takes."""
    root = tmp_path_factory.mktemp("patches64")
    return (write_translation_dataset(root / "train", SHIFTS[:2], n_frames=3, size=64, survey="s1"),
            write_translation_dataset(root / "val", [(1.0, 1.0)], n_frames=3, size=64, survey="s2", seed=50))


# --- the data --------------------------------------------------------------------

@pytest.mark.parametrize("turns", [0, 1, 2, 3])
@pytest.mark.parametrize("transpose", [False, True])
@pytest.mark.parametrize("reverse", [False, True])
def test_symmetries_move_the_vectors_with_the_imagery(turns, transpose, reverse):
    """Texture moving (dx, dy) = (3, 1) px per frame; after each symmetry, frame 1 is frame 0 moved by the
    transformed flow vector, exactly (integer shifts, interior pixels)."""
    frames = translating_texture(2, 48, 3.0, 1.0, seed=3)[..., None].astype(np.float32)
    flow = np.stack([np.full((48, 48), 3.0, np.float32), np.full((48, 48), 1.0, np.float32)])
    f, v, _ = apply_symmetry(frames, flow, np.ones((48, 48)), turns, transpose, reverse)
    dx, dy = int(v[0, 0, 0]), int(v[1, 0, 0])
    assert np.all(v[0] == dx) and np.all(v[1] == dy) and abs(dx) + abs(dy) == 4
    moved = np.roll(f[0, ..., 0], shift=(dy, dx), axis=(0, 1))
    assert np.array_equal(f[1, 8:40, 8:40, 0], moved[8:40, 8:40])


def test_sequences_are_cut_from_the_start_and_right_padded_with_the_last_frame():
    frames = np.arange(4)[:, None, None] * np.ones((4, 2, 2))
    assert fit_sequence(frames, 2)[:, 0, 0].tolist() == [0, 1]
    assert fit_sequence(frames, 6)[:, 0, 0].tolist() == [0, 1, 2, 3, 3, 3]
    assert fit_sequence(frames, 2, start=1)[:, 0, 0].tolist() == [1, 2]


def test_dataset_items_are_float_frames_flow_and_mask_in_the_requested_shape(datasets):
    data = PatchDataset(datasets[1], sequence_length=5, channels=3, crop_size=16)
    item = data[0]
    assert tuple(item["frames"].shape) == (5, 3, 16, 16) and item["frames"].dtype == torch.float32
    assert torch.equal(item["frames"][3], item["frames"][2])  # right-padded (instances hold 3 frames)
    assert torch.all(item["flow"][0] == 1.0) and torch.all(item["flow"][1] == 1.0)
    assert float(item["valid"].sum()) == 16 * 16  # centre crop rows 8..23 lie inside the valid rows 4..27
    full = PatchDataset(datasets[1])
    assert float(full[0]["valid"].sum()) == 24 * 32
    with pytest.raises(RiverFlowError, match="crop size 40 px is larger"):
        PatchDataset(datasets[1], crop_size=40)


def test_empty_dataset_folder_is_refused_with_the_fix(tmp_path):
    with pytest.raises(RiverFlowError, match="is empty: it is not a RiverFlow patch dataset"):
        PatchDataset(str(tmp_path))


# --- training --------------------------------------------------------------------------

def test_a_few_training_steps_lower_the_loss(datasets, tmp_path):
    result = train(datasets[0], "", str(tmp_path / "m.safetensors"), str(tmp_path / "log.csv"), epochs=6,
                   batch_size=4, seed=1, **FAST)
    losses = [r["train_loss"] for r in result["rows"]]
    # one AdamW step per epoch on the same batch of 4: the loss of the 6th step is below 85 % of the first
    # (measured: 2.58 -> about 2.0) and never rises above the start
    assert losses[-1] < 0.85 * losses[0] and max(losses) <= losses[0] * 1.02, losses
    rows = read_log(str(tmp_path / "log.csv"))
    assert [r["epoch"] for r in rows] == [1, 2, 3, 4, 5, 6] and tuple(rows[0]) == LOG_COLUMNS
    assert np.isnan(rows[0]["val_loss"])  # no validation data given
    assert (tmp_path / "log.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_resumed_training_gives_the_weights_of_an_uninterrupted_run(datasets, tmp_path):
    kw = dict(batch_size=2, seed=3, crop_size=24, lr=5e-4, iterations=2, sequence_length=3, augment=True,
              config=TINY_CONFIG)
    whole = train(datasets[0], datasets[1], str(tmp_path / "a.safetensors"), str(tmp_path / "a.csv"), epochs=3, **kw)
    first = train(datasets[0], datasets[1], str(tmp_path / "b.safetensors"), str(tmp_path / "b.csv"), epochs=1, **kw)
    assert len(first["rows"]) == 1
    resumed = train(datasets[0], datasets[1], str(tmp_path / "b.safetensors"), str(tmp_path / "b.csv"), epochs=3,
                    **kw)
    assert resumed["digest"] == whole["digest"]
    assert [r["train_loss"] for r in resumed["rows"]] == [r["train_loss"] for r in whole["rows"]]
    model, meta = load_model(str(tmp_path / "b.safetensors"))
    assert state_digest(model) == whole["digest"]
    assert meta["recipe"]["crop_size"] == 24 and meta["sequence_length"] == 3
    assert meta["metrics"]["val_epe"] == pytest.approx(whole["rows"][-1]["val_epe"])
    assert [d["surveys"] for d in meta["training_data"]["validation"]] == [["s2"]]


def test_cosine_schedule_runs_from_the_rate_to_one_percent_through_the_midpoint():
    assert [learning_rate_at(4e-4, "constant", k, 101) for k in (0, 50, 100)] == [4e-4] * 3
    assert learning_rate_at(4e-4, "cosine", 0, 101) == pytest.approx(4e-4, rel=1e-12)
    assert learning_rate_at(4e-4, "cosine", 50, 101) == pytest.approx(0.5 * (4e-4 + 4e-6), rel=1e-12)
    assert learning_rate_at(4e-4, "cosine", 100, 101) == pytest.approx(4e-6, rel=1e-12)
    rates = [learning_rate_at(1.0, "cosine", k, 30) for k in range(30)]
    assert all(a > b for a, b in zip(rates, rates[1:]))


def test_cosine_run_resumed_after_a_cancel_gives_the_uninterrupted_weights(datasets, tmp_path):
    kw = dict(batch_size=2, seed=3, lr=5e-3, iterations=2, sequence_length=3, augment=False,
              config=TINY_CONFIG, lr_schedule="cosine")
    whole = train(datasets[0], "", str(tmp_path / "a.safetensors"), str(tmp_path / "a.csv"), epochs=3, **kw)
    constant = train(datasets[0], "", str(tmp_path / "c.safetensors"), str(tmp_path / "c.csv"), epochs=3,
                     **dict(kw, lr_schedule="constant"))
    assert constant["digest"] != whole["digest"]  # the schedule acts
    # cancelled in its second epoch: the checkpoint holds epoch 1; the rerun follows the same schedule
    calls = []
    stop = Progress(lambda pct, msg: calls.append(msg), lambda: any("epoch 2/3" in (m or "") for m in calls))
    with pytest.raises(Cancelled):
        train(datasets[0], "", str(tmp_path / "b.safetensors"), str(tmp_path / "b.csv"), epochs=3, progress=stop,
              **kw)
    # the cancel came in epoch 2: epoch 1 is in the checkpoint, so the rerun really resumes
    from riverflow.models.weights import read_model_file

    assert int(read_model_file(checkpoint_path(str(tmp_path / "b.safetensors")))[2]["epoch"]) == 1
    resumed = train(datasets[0], "", str(tmp_path / "b.safetensors"), str(tmp_path / "b.csv"), epochs=3, **kw)
    assert resumed["digest"] == whole["digest"]
    assert load_model(str(tmp_path / "b.safetensors"))[1]["recipe"]["lr_schedule"] == "cosine"


def test_unknown_schedule_is_refused_with_the_choices(datasets, tmp_path):
    with pytest.raises(RiverFlowError, match="LR_SCHEDULE 'step' is unknown; choose constant or cosine"):
        train(datasets[0], "", str(tmp_path / "m.safetensors"), str(tmp_path / "log.csv"), epochs=1, batch_size=2,
              **dict(FAST, lr_schedule="step"))
    assert sorted(os.listdir(tmp_path)) == []


def test_resuming_with_another_configuration_names_what_differs(datasets, tmp_path):
    out = str(tmp_path / "m.safetensors")
    train(datasets[0], "", out, str(tmp_path / "log.csv"), epochs=1, batch_size=4, **FAST)
    assert os.path.isfile(checkpoint_path(out))
    other = dict(FAST, config="small")
    with pytest.raises(RiverFlowError, match=r"another MF-RAFT configuration \(differs in .*feature_dim"):
        train(datasets[0], "", out, str(tmp_path / "log.csv"), epochs=2, batch_size=4, **other)


def test_cancel_leaves_no_model_and_no_log(datasets, tmp_path):
    calls = []
    progress = Progress(lambda pct, msg: calls.append(pct), lambda: len(calls) >= 1)
    with pytest.raises(Cancelled):
        train(datasets[0], "", str(tmp_path / "m.safetensors"), str(tmp_path / "log.csv"), epochs=2, batch_size=2,
              progress=progress, **FAST)
    assert sorted(os.listdir(tmp_path)) == []


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has CUDA")
def test_training_on_cuda_where_there_is_none_is_refused_clearly(datasets, tmp_path):
    with pytest.raises(RiverFlowError, match="DEVICE is 'cuda' but"):
        train(datasets[0], "", str(tmp_path / "m.safetensors"), str(tmp_path / "log.csv"), epochs=1, batch_size=1,
              device="cuda", **FAST)


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _torchrun_launcher_works():
    """False where torchrun's own TCP store cannot be made: torch 2.4+ built without libuv.

    torchrun's static rendezvous builds ``TCPStore(...)`` with torch's default libuv backend and no way to
    turn it off; Debian's python3-torch 2.x (Debian 13, unstable) is built without libuv, so there the
    launcher fails before any rank starts ("use_libuv was requested but PyTorch was build without libuv
    support"). The ranks themselves take USE_LIBUV=0 (torch.distributed's env:// rendezvous reads it).
    """
    import datetime

    import torch.distributed as dist

    try:
        dist.TCPStore("127.0.0.1", _free_port(), 1, True, datetime.timedelta(seconds=30))
    except RuntimeError as err:
        if "libuv" in str(err):
            return False
        raise
    return True


def _two_ranks(args, env, tmp_path):
    """Run ``python3 -m riverflow.models.train ARGS`` as 2 data-parallel ranks; (exit code, output).

    With torchrun where its launcher works; else the two ranks are started here with the environment
    torchrun gives its workers (RANK, LOCAL_RANK, WORLD_SIZE, LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT),
    which is all that models.training reads.
    """
    port = str(_free_port())
    if _torchrun_launcher_works():
        # --redirects 1 --tee 1: torch 1.13's launcher fails on Python 3.11 with the default "0" (an IntFlag
        # change); redirecting stdout and teeing it keeps every rank's lines on our stdout
        cmd = ["/usr/bin/python3", "-m", "torch.distributed.run", "--nproc_per_node", "2", "--master_addr",
               "127.0.0.1", "--master_port", port, "--redirects", "1", "--tee", "1",
               "--log_dir", str(tmp_path / "logs"), "-m", "riverflow.models.train"] + args
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300, cwd=str(tmp_path))
        return proc.returncode, proc.stdout + proc.stderr
    ranks, logs = [], [tmp_path / f"rank{rank}.log" for rank in range(2)]
    for rank, log in enumerate(logs):
        rank_env = dict(env, RANK=str(rank), LOCAL_RANK=str(rank), WORLD_SIZE="2", LOCAL_WORLD_SIZE="2",
                        MASTER_ADDR="127.0.0.1", MASTER_PORT=port, USE_LIBUV="0")
        with open(log, "w") as out:  # a file, not a pipe: a rank blocked on a full pipe would stall both
            ranks.append(subprocess.Popen(["/usr/bin/python3", "-m", "riverflow.models.train"] + args,
                                          env=rank_env, stdout=out, stderr=subprocess.STDOUT, cwd=str(tmp_path)))
    codes = [r.wait(timeout=300) for r in ranks]
    return max(codes), "".join(log.read_text() for log in logs)


@pytest.mark.parametrize("sequence_length", [3, 2])  # 2: two-frame RAFT, the Fuse-GRU gets no gradient
def test_two_process_torchrun_gloo_keeps_identical_weights_on_both_ranks(datasets, tmp_path, sequence_length):
    out = tmp_path / "ddp.safetensors"
    config = tmp_path / "tiny.json"
    config.write_text(json.dumps(TINY_CONFIG))
    env = dict(os.environ, PYTHONPATH=PKGROOT, OMP_NUM_THREADS="1")
    args = ["--train", datasets[0], "--val", datasets[1], "--output", str(out), "--epochs", "1",
            "--batch-size", "1", "--iterations", "2", "--sequence-length", str(sequence_length),
            "--device", "cpu", "--seed", "5", "--config", str(config)]
    returncode, output = _two_ranks(args, env, tmp_path)
    assert returncode == 0, output
    digests = dict(re.search(r"(rank \d) weights sha256 (\w+)", line).groups()
                   for line in output.splitlines() if "weights sha256" in line)
    assert sorted(digests) == ["rank 0", "rank 1"]
    assert digests["rank 0"] == digests["rank 1"]
    model, meta = load_model(str(out))
    assert state_digest(model) == digests["rank 0"]
    # 4 training instances over 2 ranks, batch 1: 2 steps per rank per epoch
    assert meta["recipe"]["world_size"] == 2 and meta["sequence_length"] == sequence_length
    assert len(read_log(str(tmp_path / "ddp.log.csv"))) == 1


# --- the toolbox step ------------------------------------------------------------

def test_trainmodel_writes_a_loadable_model_and_the_epoch_log(run_alg, datasets64, tmp_path):
    out, log = str(tmp_path / "model.safetensors"), str(tmp_path / "train.csv")
    res = run_alg("riverflow:trainmodel", {
        "TRAIN_DATA": datasets64[0], "VALIDATION_DATA": datasets64[1], "EPOCHS": 2, "BATCH_SIZE": 2,
        "ITERATIONS": 2, "SEQUENCE_LENGTH": 3, "DEVICE": 1, "SEED": 4, "AUGMENT": False,
        "OUTPUT_MODEL": out, "OUTPUT_LOG": log})
    assert res["OUTPUT_MODEL"] == out and res["EPOCHS_DONE"] == 2
    rows = read_log(log)
    assert len(rows) == 2
    assert res["VAL_EPE"] == pytest.approx(rows[-1]["val_epe"], rel=1e-5)
    assert 0 <= res["VAL_FL"] <= 100 and 0 <= res["VAL_AAE"] < 180
    model, meta = load_model(out)
    assert meta["config_name"] == "small" and meta["sequence_length"] == 3
    assert meta["recipe"]["epochs"] == 2 and meta["recipe"]["lr"] == pytest.approx(1e-4)
    assert meta["recipe"]["lr_schedule"] == "constant"  # the paper's fixed rate by default
    assert os.path.isfile(res["OUTPUT_CURVES"])


def test_trainmodel_explains_an_empty_dataset_folder(run_alg, tmp_path):
    from qgis.core import QgsProcessingException

    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(QgsProcessingException, match="is empty: it is not a RiverFlow patch dataset"):
        run_alg("riverflow:trainmodel", {"TRAIN_DATA": str(empty), "EPOCHS": 1,
                                         "OUTPUT_MODEL": str(tmp_path / "m.safetensors"),
                                         "OUTPUT_LOG": str(tmp_path / "log.csv")})
    assert not (tmp_path / "m.safetensors").exists() and not (tmp_path / "log.csv").exists()


@pytest.mark.slow
@pytest.mark.qgis_process
def test_trainmodel_runs_from_qgis_process(qgis_process, datasets64, tmp_path):
    out, log = tmp_path / "qp.safetensors", tmp_path / "qp.csv"
    res = qgis_process("riverflow:trainmodel", {
        "TRAIN_DATA": datasets64[0], "VALIDATION_DATA": datasets64[1], "EPOCHS": 1, "BATCH_SIZE": 2,
        "ITERATIONS": 2, "SEQUENCE_LENGTH": 3, "DEVICE": 1, "AUGMENT": "false", "LR_SCHEDULE": 1,
        "OUTPUT_MODEL": str(out), "OUTPUT_LOG": str(log)})
    results = res["results"]
    assert results["EPOCHS_DONE"] == 1
    assert results["VAL_EPE"] == pytest.approx(read_log(str(log))[0]["val_epe"], rel=1e-5)
    model, meta = load_model(str(out))
    assert meta["sequence_length"] == 3 and meta["recipe"]["iterations"] == 2
    assert meta["recipe"]["lr_schedule"] == "cosine"


def test_domain_randomisation_keeps_flow_consistent_and_gray_sources_gray(datasets):
    """With augmentation each item's flow is a symmetry of the stored (dx, dy) (|d| kept), and a gray
    dataset replicated to RGB keeps three equal channels."""
    data = PatchDataset(datasets[0], sequence_length=3, channels=3, augment=True, seed=9)
    for epoch in range(3):
        data.set_epoch(epoch)
        for i, (dx, dy) in enumerate(SHIFTS):
            item = data[i]
            f = item["flow"]
            assert torch.allclose(torch.hypot(f[0], f[1]), torch.full((32, 32), float(np.hypot(dx, dy))), atol=1e-5)
            assert sorted(np.abs([float(f[0, 0, 0]), float(f[1, 0, 0])]).round(5)) == \
                sorted(np.abs([dx, dy]).round(5))
            frames = item["frames"]
            assert torch.equal(frames[:, 0], frames[:, 1]) and torch.equal(frames[:, 1], frames[:, 2])
            assert 0.0 <= float(frames.min()) and float(frames.max()) <= 255.0
