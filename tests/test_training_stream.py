"""The on-the-fly synthetic training stream (engine/patches/synthetic.py, models/stream.py) and training on
it: GDAL-free instances with known geometry, reproducible batches, loss falling, exact resumption, compact
checkpoints."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from conftest import PKGROOT  # noqa: E402
from mfraft_fixtures import TINY_CONFIG, one_thread  # noqa: E402,F401 (one_thread: autouse)
from riverflow.engine.patches.synthetic import InstanceSampling, world_instances  # noqa: E402
from riverflow.models.stream import StreamBatches, WorldChunks, world_seed  # noqa: E402
from riverflow.models.training import state_digest, train  # noqa: E402
from riverflow.models.weights import load_model  # noqa: E402

#: the cheapest worlds: the `small` preset (256 x 160 px at 10 fps), 32 px patches of 3 frames
SMALL = InstanceSampling(sequence_length=3, patch_size=32, points=1, presets=("small",))
STREAM = {"patch_size": 32, "points": 1, "presets": ["small"], "validation_instances": 0}



@pytest.fixture(scope="module")
def world():
    """One stream world of the `moderate` preset (96 px patches of 6 frames) and the world it came from."""
    from riverflow.engine.patches.synthetic import _world

    sampling = InstanceSampling(points=1, presets=("moderate",))
    seed = world_seed(0, "train", 3)
    return world_instances(seed, sampling), _world("moderate", seed, 36)[0]


def test_instances_come_without_gdal(tmp_path):
    """A fresh interpreter in which `import osgeo` fails still makes instances: the stream needs no GDAL."""
    script = ("import sys, builtins\n"
              "real = builtins.__import__\n"
              "def guard(name, *a, **k):\n"
              "    if name.split('.')[0] == 'osgeo': raise ImportError('no GDAL here')\n"
              "    return real(name, *a, **k)\n"
              "builtins.__import__ = guard\n"
              f"sys.path.insert(0, {str(PKGROOT)!r})\n"
              "from riverflow.engine.patches.synthetic import InstanceSampling, world_instances\n"
              "out = world_instances(12345, InstanceSampling(sequence_length=3, patch_size=32, points=1,"
              " presets=('small',)))\n"
              "print(len(out), out[0]['frames'].shape, 'osgeo' in sys.modules)\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300,
                          env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert done.returncode == 0, done.stderr[-2000:]
    # Eq. 8: 1 point x 3 resolutions x 2 strides
    assert done.stdout.split() == ["6", "(3,", "32,", "32)", "False"]


def test_targets_are_the_fem_field_rotated_with_the_patch_in_px_per_stride(world):
    """Eq. 3, 5, 7 against the exact flow: at the patch centre the target is the true velocity rotated by
    theta, times dt / R, within the FEM's model error (magnitude bias at most 4 %, rotation at most 3 deg)."""
    instances, w = world
    checked = 0
    for inst in instances:
        m = inst["meta"]
        c = 48  # pixel (48, 48) of a 96 px patch is half a pixel off its centre along each axis
        if not inst["valid"][c, c]:
            continue
        t = math.radians(m["rotation_deg"])
        a = b = 0.5  # patch offsets of pixel (48, 48)
        x = m["x"] + m["resolution"] * (a * math.cos(t) - b * math.sin(t))
        y = m["y"] - m["resolution"] * (a * math.sin(t) + b * math.cos(t))
        u, v = (float(q[0]) for q in w.flow.velocity(np.array([x]), np.array([y])))
        ur, vr = u * math.cos(t) - v * math.sin(t), u * math.sin(t) + v * math.cos(t)
        want = np.array([ur * m["dt"] / m["resolution"], -vr * m["dt"] / m["resolution"]])
        got = inst["flow"][:, c, c].astype(np.float64)
        ratio = np.hypot(*got) / np.hypot(*want)
        angle = math.degrees(math.atan2(want[0] * got[1] - want[1] * got[0], want @ got))
        assert 0.99 <= ratio <= 1.045 and abs(angle) <= 3.1, (ratio, angle, m)
        checked += 1
    assert checked >= 4


def test_the_imagery_moves_by_the_target_flow(world):
    """Frame 1 is frame 0 moved by the target: a DIS flow between them, over the valid centre, has the
    target's median within 0.3 px per stride (the pictures are rendered, orthorectified and rotated)."""
    import cv2

    instances, _ = world
    errors = []
    for inst in instances:
        f0, f1 = inst["frames"][0], inst["frames"][1]
        dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
        flow = dis.calc(f0, f1, None)
        inner = np.zeros_like(inst["valid"], dtype=bool)
        inner[24:72, 24:72] = True
        sel = inner & (inst["valid"] > 0)
        if sel.mean() < 0.1:
            continue
        target = np.array([np.median(inst["flow"][0][sel]), np.median(inst["flow"][1][sel])])
        measured = np.array([np.median(flow[..., 0][sel]), np.median(flow[..., 1][sel])])
        errors.append(float(np.hypot(*(measured - target))))
    assert len(errors) >= 4 and np.median(errors) < 0.3, errors


def test_a_stream_batch_is_the_same_whatever_the_workers_and_the_resume_point():
    chunks = WorldChunks(SMALL, seed=5, crop_size=24, augment=True)
    assert chunks.per_world == 6
    one = list(StreamBatches(chunks, batch_size=2, channels=3, workers=0).steps(0, 4))
    two = list(StreamBatches(chunks, batch_size=2, channels=3, workers=2).steps(0, 4))
    later = list(StreamBatches(chunks, batch_size=2, channels=3, workers=0).steps(2, 2))
    for a, b in zip(one, two):
        assert all(torch.equal(a[k], b[k]) for k in ("frames", "flow", "valid"))
    for a, b in zip(one[2:], later):
        assert all(torch.equal(a[k], b[k]) for k in ("frames", "flow", "valid"))
    assert one[0]["frames"].shape == (2, 3, 3, 24, 24)
    # a batch mixes the B = 2 worlds of its window; another seed gives other worlds
    assert world_seed(5, "train", 0) != world_seed(6, "train", 0) >= 10_000
    assert not torch.equal(one[0]["frames"], one[1]["frames"])


def test_the_stream_trains_a_network_and_resumes_bit_identically(tmp_path):
    """The Done-when test of issue 21: a tiny MF-RAFT on the stream (one world of 6 instances over and
    over, no augmentation) for 6 epochs x 4 steps: the training loss of the last epoch is below 75 % of the
    first (measured 2.36 -> 1.32); stopped after 2 epochs and resumed, the run ends with bit-identical
    weights and the same losses."""
    kw = dict(batch_size=3, lr=2e-3, iterations=3, sequence_length=3, config=TINY_CONFIG, steps_per_epoch=4,
              augment=False, seed=2, stream=dict(STREAM, worlds=1))
    whole = train("", "", str(tmp_path / "a.safetensors"), str(tmp_path / "a.csv"), epochs=6, **kw)
    losses = [r["train_loss"] for r in whole["rows"]]
    assert losses[-1] < 0.75 * losses[0], losses
    first = train("", "", str(tmp_path / "b.safetensors"), str(tmp_path / "b.csv"), epochs=2, **kw)
    assert len(first["rows"]) == 2
    resumed = train("", "", str(tmp_path / "b.safetensors"), str(tmp_path / "b.csv"), epochs=6, **kw)
    assert resumed["digest"] == whole["digest"]
    assert [r["train_loss"] for r in resumed["rows"]] == losses
    model, meta = load_model(str(tmp_path / "b.safetensors"))
    assert state_digest(model) == whole["digest"]
    assert meta["recipe"]["data"] == "stream"
    assert meta["training_data"]["train"][0]["sampling"]["patch_size"] == 32


def test_endless_stream_with_augmentation_and_its_validation_worlds_resume_exactly(tmp_path):
    kw = dict(batch_size=2, lr=1e-3, iterations=2, sequence_length=3, config=TINY_CONFIG, steps_per_epoch=3,
              crop_size=24, augment=True, seed=4, stream=dict(STREAM, validation_instances=6), workers=1)
    whole = train("", "", str(tmp_path / "a.safetensors"), str(tmp_path / "a.csv"), epochs=2, **kw)
    train("", "", str(tmp_path / "b.safetensors"), str(tmp_path / "b.csv"), epochs=1, **kw)
    resumed = train("", "", str(tmp_path / "b.safetensors"), str(tmp_path / "b.csv"), epochs=2, **kw)
    assert resumed["digest"] == whole["digest"]
    assert all(np.isfinite(r["val_epe"]) for r in whole["rows"])
    assert [r["val_loss"] for r in resumed["rows"]] == [r["val_loss"] for r in whole["rows"]]


def test_compact_checkpoint_resumes_bit_identically_and_is_smaller(tmp_path):
    """24-bit weights and 8-bit moments: the checkpoint of the tiny network shrinks to under half of the
    float32 one, and a run resumed from it equals the uninterrupted compact run bit for bit."""
    kw = dict(batch_size=2, lr=1e-3, iterations=2, sequence_length=3, config=TINY_CONFIG, steps_per_epoch=2,
              augment=False, seed=1, stream=dict(STREAM, worlds=1))
    exact = train("", "", str(tmp_path / "e.safetensors"), str(tmp_path / "e.csv"), epochs=1, **kw)
    whole = train("", "", str(tmp_path / "a.safetensors"), str(tmp_path / "a.csv"), epochs=3,
                  checkpoint_format="compact", **kw)
    train("", "", str(tmp_path / "b.safetensors"), str(tmp_path / "b.csv"), epochs=1, checkpoint_format="compact",
          **kw)
    small = os.path.getsize(tmp_path / "b.checkpoint.safetensors")
    assert small < 0.5 * os.path.getsize(exact["checkpoint"])
    resumed = train("", "", str(tmp_path / "b.safetensors"), str(tmp_path / "b.csv"), epochs=3,
                    checkpoint_format="compact", **kw)
    assert resumed["digest"] == whole["digest"]
    model, _ = load_model(str(tmp_path / "b.safetensors"))
    assert state_digest(model) == whole["digest"]


def test_24_bit_weights_and_8_bit_moments_keep_their_stated_precision():
    from riverflow.models.compact_state import decode_24, dequantise_moment, encode_24, quantise_moment

    rng = np.random.default_rng(0)
    w = (rng.standard_normal(5000) * 0.05).astype(np.float32)
    back = decode_24(encode_24(w), w.shape)
    assert np.max(np.abs(back - w) / np.abs(w)) <= 2.0 ** -16
    assert np.array_equal(decode_24(encode_24(back), w.shape), back)  # rounding twice changes nothing
    v = np.exp(rng.uniform(-20, -2, 5000)).astype(np.float32)  # second moments over 8 decades
    v[::97] = 0.0
    q = dequantise_moment(*quantise_moment(v, False), v.shape, False)
    nz = v > 0
    assert np.all(q[~nz] == 0) and np.max(np.abs(q[nz] / v[nz] - 1)) < 0.045
    m = (rng.standard_normal(5000) * np.exp(rng.uniform(-12, -4, 5000))).astype(np.float32)
    qm = dequantise_moment(*quantise_moment(m, True), m.shape, True)
    assert np.all(np.sign(qm) == np.sign(m)) and np.max(np.abs(qm / m - 1)) < 0.068


def test_command_line_needs_train_folders_or_the_stream():
    done = subprocess.run([sys.executable, "-m", "riverflow.models.train", "--output", "/tmp/x.safetensors"],
                          capture_output=True, text=True, cwd=str(PKGROOT), timeout=120)
    assert done.returncode == 2 and "--stream" in done.stderr


def test_bf16_autocast_forward_stays_within_a_few_hundredths_of_a_pixel_of_float32():
    """--precision bf16 runs the network under autocast (CUDA on a GPU; the same code path on the CPU here):
    the final flow of the tiny network differs from float32 by under 0.05 px (measured 0.023 px at a mean
    |flow| of 0.9 px), and the output, on which the loss is computed, is float32."""
    from riverflow.models.mfraft import build_mfraft
    from riverflow.models.training import _autocast

    torch.manual_seed(0)
    model = build_mfraft(TINY_CONFIG).eval()
    frames = torch.rand(2, 3, 3, 32, 32) * 255
    with torch.no_grad():
        exact = model(frames, iterations=3)[-1]
        with _autocast("bf16", torch.device("cpu"))():
            low = model(frames, iterations=3)[-1]
    assert float((exact - low.float()).abs().max()) < 0.05


def test_trainmodel_needs_training_folders_or_the_stream(run_alg, tmp_path):
    from qgis.core import QgsProcessingException

    with pytest.raises(QgsProcessingException, match="No TRAIN_DATA given.*set STREAM"):
        run_alg("riverflow:trainmodel", {"EPOCHS": 1, "OUTPUT_MODEL": str(tmp_path / "m.safetensors"),
                                         "OUTPUT_LOG": str(tmp_path / "log.csv")})
    with pytest.raises(QgsProcessingException, match="needs STEPS_PER_EPOCH"):
        run_alg("riverflow:trainmodel", {"STREAM": True, "EPOCHS": 1, "OUTPUT_MODEL": str(tmp_path / "m.safetensors"),
                                         "OUTPUT_LOG": str(tmp_path / "log.csv")})
    assert not (tmp_path / "m.safetensors").exists()


def test_stream_clip_windows_are_one_stride_apart_and_their_target_spans_the_stride(monkeypatch):
    """StreamClips (weights trained with the median removed): every window's frames are ``s`` stack frames
    apart and its target is ``s`` times the per-frame FEM flow. Read on the windows before the median is
    removed (that step is proved on exact motion, tests/test_exact_motion.py), DIS between frames 0 and 1
    over the target gives the same ratio whatever the stride: these rendered surveys keep their static bed,
    so DIS reads them 0.2-1.3 x the target (mostly 0.5-0.9), but a target of one frame's motion would
    read s x that."""
    import cv2

    from riverflow.models import dataset, exact_motion
    from riverflow.models.stream import StreamClips

    strides = []

    def raw_window(rng, clip, stride, n):
        strides.append(stride)
        start = int(rng.integers(0, clip.shape[0] - (n - 1) * stride))
        return clip[start:start + (n - 1) * stride + 1:stride]

    monkeypatch.setattr(exact_motion, "window_with_median_removed", raw_window)
    for key, value in (("noise_sigma", (0.0, 0.0)), ("blur_probability", 0.0)):
        monkeypatch.setitem(dataset.AUGMENTATION, key, value)
    ratios = {}
    for seed in (3, 4):
        strides.clear()
        item = StreamClips(seed=seed, sequence_length=6, patch_size=96)[0]
        assert tuple(item["frames"].shape[1:]) == (6, 1, 96, 96) and tuple(item["flow"].shape[1:]) == (2, 96, 96)
        for k, (frames, flow, valid) in enumerate(zip(item["frames"].numpy(), item["flow"].numpy(),
                                                      item["valid"].numpy())):
            sel = np.zeros(valid.shape, dtype=bool)
            sel[24:72, 24:72] = True
            sel &= valid > 0
            if sel.mean() < 0.1:
                continue
            f0, f1 = (np.clip(frames[j, 0], 0, 255).astype(np.uint8) for j in (0, 1))
            measured = np.median(cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM).calc(f0, f1, None)[sel],
                                 axis=0)
            target = np.array([np.median(flow[0][sel]), np.median(flow[1][sel])])
            ratios.setdefault(strides[k] > 1, []).append(float(measured @ target / (target @ target)))
    assert len(ratios.get(True, [])) >= 8, ratios
    assert 0.35 < np.median(ratios[True]) < 1.2 and max(ratios[True]) < 1.5, ratios
