"""MF-RAFT network, loss, weights file and inference (models/), on tiny CPU tensors."""

import json
import os
import pickle

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from riverflow.engine.errors import RiverFlowError  # noqa: E402
from riverflow.models import weights as weights_io  # noqa: E402
from riverflow.models.correlation import CorrelationPyramid  # noqa: E402
from riverflow.models.inference import predict_flow, select_device  # noqa: E402
from riverflow.models.loss import flow_error_sums, flow_metrics, sequence_loss  # noqa: E402
from riverflow.models.mfraft import CONFIGS, build_mfraft, parameter_count  # noqa: E402
from riverflow.models.update import convex_upsample  # noqa: E402


@pytest.fixture(autouse=True, scope="module")
def one_thread():
    """Tiny tensors on a shared 2-core machine: one thread is several times faster than two."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(scope="module")
def small():
    torch.manual_seed(0)
    return build_mfraft("small").eval()


# --- shapes and structure ---------------------------------------------------

@pytest.mark.parametrize("n", [2, 5])
def test_forward_returns_one_flow_per_iteration_at_input_size_not_divisible_by_8(small, n):
    frames = torch.rand(2, n, 3, 61, 75) * 255
    with torch.no_grad():
        flows = small(frames, iterations=3)
    assert len(flows) == 3
    assert [tuple(f.shape) for f in flows] == [(2, 2, 61, 75)] * 3
    assert all(torch.isfinite(f).all() for f in flows)


def test_the_final_flow_alone_is_the_last_of_all_iterations_bit_for_bit(small):
    """At inference only the last iteration is upsampled, and the mask head is skipped before it: the
    flow is the same bytes as the last of all iterations' flows."""
    torch.manual_seed(1)
    frames = torch.rand(2, 4, 3, 64, 72) * 255
    with torch.no_grad():
        every = small(frames, iterations=4, all_iterations=True)
        final = small(frames, iterations=4, all_iterations=False)
    assert len(final) == 1 and torch.equal(final[0], every[-1])


def test_gray_frames_equal_the_same_frames_replicated_to_rgb(small):
    gray = torch.rand(1, 3, 1, 64, 64) * 255
    with torch.no_grad():
        a = small(gray, iterations=2)[-1]
        b = small(gray.expand(-1, -1, 3, -1, -1).contiguous(), iterations=2)[-1]
    assert torch.equal(a, b)


def test_shape_errors_name_the_expected_layout(small):
    with pytest.raises(ValueError, match=r"\(batch, N, channels, height, width\)"):
        small(torch.rand(3, 64, 64))
    with pytest.raises(ValueError, match="at least 2 frames"):
        small(torch.rand(1, 1, 3, 64, 64))
    with pytest.raises(ValueError, match="1 \\(gray\\) or 3 \\(RGB\\) channels"):
        small(torch.rand(1, 2, 4, 64, 64))


def test_n2_is_plain_raft_the_fuse_gru_passes_frame_features_through(small):
    """N = 2: F_ref = f_0 and F_tgt = f_1 exactly, and the Fuse-GRU weights have no influence."""
    features = torch.randn(2, 2, 96, 8, 8)
    ref, tgt = small.fuse_gru(features)
    assert torch.equal(ref, features[:, 0]) and torch.equal(tgt, features[:, 1])

    frames2 = torch.rand(1, 2, 3, 64, 64) * 255
    frames5 = torch.rand(1, 5, 3, 64, 64) * 255
    other = build_mfraft("small").eval()
    other.load_state_dict(small.state_dict())
    with torch.no_grad():
        for p in other.fuse_gru.parameters():
            p.normal_()
        assert torch.equal(small(frames2, iterations=2)[-1], other(frames2, iterations=2)[-1])
        # ... while for N = 5 the fusion does change the result
        assert not torch.allclose(small(frames5, iterations=2)[-1], other(frames5, iterations=2)[-1])


def test_parameter_counts_match_the_docstrings_and_raft_full_size():
    full, small = build_mfraft("full"), build_mfraft("small")
    assert parameter_count(full) == 8_797_248
    assert parameter_count(small) == 1_286_064
    # without the Fuse-GRU the full configuration is RAFT's full model (torchvision raft_large: 5,257,536)
    assert parameter_count(full) - parameter_count(full.fuse_gru) == 5_257_536
    assert parameter_count(small.fuse_gru) == 497_952


def test_fuse_gru_target_is_the_reference_moved_one_frame_for_a_steady_translation(small):
    """Shared weights on the one-frame-shifted sequence: F_tgt(x) = F_ref(x - d) for per-frame features
    that translate by d = 1 cell per frame (circular shift, so no border effect)."""
    torch.manual_seed(1)
    base = torch.randn(1, 96, 16, 16)
    features = torch.stack([torch.roll(base, shifts=k, dims=3) for k in range(5)], dim=1)
    with torch.no_grad():
        small.fuse_gru.cell.convz.padding_mode = "circular"
        small.fuse_gru.cell.convr.padding_mode = "circular"
        small.fuse_gru.cell.convq.padding_mode = "circular"
        try:
            ref, tgt = small.fuse_gru(features)
        finally:
            for conv in (small.fuse_gru.cell.convz, small.fuse_gru.cell.convr, small.fuse_gru.cell.convq):
                conv.padding_mode = "zeros"
    assert torch.allclose(tgt, torch.roll(ref, shifts=1, dims=3), atol=1e-5)
    assert not torch.allclose(ref, features[:, 0])  # and the fusion did something


def test_correlation_lookup_peaks_at_the_true_displacement():
    """Target features = reference moved by (dx, dy) = (2, -1) cells: the window entry at that offset is
    the self-correlation |f|^2 / sqrt(D), the maximum of the window."""
    torch.manual_seed(0)
    ref = torch.randn(1, 32, 16, 16)
    tgt = torch.roll(ref, shifts=(-1, 2), dims=(2, 3))  # content at x moves to x + (2, -1)
    pyramid = CorrelationPyramid(ref, tgt, levels=2, radius=3)
    ys, xs = torch.meshgrid(torch.arange(16.0), torch.arange(16.0), indexing="ij")
    coords = torch.stack([xs, ys])[None]
    window = pyramid(coords)[0, :49].view(7, 7, 16, 16)  # level 0: [dy + r, dx + r]
    inner = (slice(2, 13), slice(3, 13))  # away from the wrap-around of roll
    peak = window.flatten(0, 1).argmax(dim=0)[inner]
    assert (peak == (-1 + 3) * 7 + (2 + 3)).all()
    expected = (ref[0] ** 2).sum(0) / 32 ** 0.5
    assert torch.allclose(window[2, 5][inner], expected[inner], atol=1e-4)


def test_convex_upsampling_of_a_uniform_flow_is_eight_times_the_coarse_vector():
    flow = torch.tensor([1.25, -0.5]).view(1, 2, 1, 1).expand(1, 2, 4, 5).contiguous()
    up = convex_upsample(flow, torch.randn(1, 64 * 9, 4, 5))
    assert up.shape == (1, 2, 32, 40)
    # interior pixels: all 9 neighbours exist, the convex mix of equal vectors is that vector
    assert torch.allclose(up[0, 0, 8:24, 8:32], torch.full((16, 24), 10.0), atol=1e-5)
    assert torch.allclose(up[0, 1, 8:24, 8:32], torch.full((16, 24), -4.0), atol=1e-5)


def test_flow_init_is_taken_in_input_pixels_per_step(small):
    """The coarse flow the first update starts from is flow_init / 8 (RAFT works at 1/8 resolution)."""
    init = torch.zeros(1, 2, 64, 64)
    init[:, 0] = 4.0
    init[:, 1] = -2.0
    assert torch.allclose(small._coarse_flow(init, (0, 0, 0, 0), 1, 64, 64),
                          torch.tensor([0.5, -0.25]).view(1, 2, 1, 1).expand(1, 2, 8, 8))


# --- loss and metrics --------------------------------------------------------

def test_sequence_loss_equals_a_hand_computation():
    target = torch.zeros(1, 2, 1, 2)
    target[0, :, 0, 0] = torch.tensor([1.0, 2.0])
    target[0, :, 0, 1] = torch.tensor([5.0, 5.0])
    valid = torch.tensor([[[1.0, 0.0]]])  # the second pixel is not water
    p1 = torch.zeros(1, 2, 1, 2)                      # |d| at the valid pixel: 1 + 2 -> mean 1.5
    p2 = target.clone()
    p2[0, :, 0, 0] = torch.tensor([1.5, 1.0])         # |d|: 0.5 + 1.0 -> mean 0.75
    p2[0, :, 0, 1] = 100.0                            # invalid: must not count
    # weights gamma^(n-1-i): 0.8 for the first, 1 for the last prediction
    assert float(sequence_loss([p1, p2], target, valid, gamma=0.8)) == pytest.approx(0.8 * 1.5 + 0.75)


def test_epe_aae_and_outliers_follow_eq_9_11_and_the_3px_5pct_rule():
    ref = torch.tensor([[0.0, 0.0], [10.0, 0.0], [10.0, 0.0], [100.0, 0.0], [7.0, 7.0]]).T.reshape(1, 2, 1, 5)
    pred = torch.tensor([[3.0, 4.0], [10.2, 0.0], [13.5, 0.0], [103.5, 0.0], [-7.0, -7.0]]).T.reshape(1, 2, 1, 5)
    valid = torch.tensor([[[1.0, 1.0, 1.0, 1.0, 0.0]]])
    m = flow_metrics(flow_error_sums(pred, ref, valid))
    assert m["epe"] == pytest.approx((5.0 + 0.2 + 3.5 + 3.5) / 4)
    aae = [np.degrees(np.arccos(1 / np.sqrt(26.0))),                      # Eq. 11 with the +1 terms
           np.degrees(np.arccos((102 + 1) / np.sqrt((10.2 ** 2 + 1) * 101))),
           np.degrees(np.arccos((135 + 1) / np.sqrt((13.5 ** 2 + 1) * 101))),
           np.degrees(np.arccos((10350 + 1) / np.sqrt((103.5 ** 2 + 1) * 10001)))]
    assert m["aae"] == pytest.approx(np.mean(aae), rel=1e-6)  # float32 inputs
    # outliers: (3,4) vs 0 (5 px > 3 and > 0) and 13.5 vs 10 (3.5 > 3 and > 0.5); not 103.5 vs 100 (3.5 < 5)
    assert m["fl"] == pytest.approx(50.0)


# --- weights file -------------------------------------------------------------

def test_saved_weights_reload_bit_for_bit_with_metadata(small, tmp_path):
    path = tmp_path / "m.safetensors"
    weights_io.save_model(path, small, sequence_length=5, training_data={"surveys": ["a"]},
                          recipe={"lr": 1e-4}, metrics={"val_epe": 0.25})
    model, meta = weights_io.load_model(str(path))
    a, b = small.state_dict(), model.state_dict()
    assert a.keys() == b.keys()
    assert all(a[k].dtype == b[k].dtype and torch.equal(a[k], b[k]) for k in a)
    assert meta["config"] == CONFIGS["small"] and meta["config_name"] == "small"
    assert meta["sequence_length"] == 5 and meta["parameters"] == 1_286_064
    assert meta["metrics"] == {"val_epe": 0.25} and meta["training_data"] == {"surveys": ["a"]}
    assert not model.training


def test_weights_file_is_plain_safetensors_readable_by_hand(small, tmp_path):
    """8-byte little-endian header length, JSON header, raw little-endian float32 bytes."""
    path = tmp_path / "m.safetensors"
    weights_io.save_model(path, small, sequence_length=2)
    data = path.read_bytes()
    n = int.from_bytes(data[:8], "little")
    header = json.loads(data[8:8 + n])
    entry = header["model.flow_head.conv2.bias" if "model.flow_head.conv2.bias" in header
                   else "model.update_block.flow_head.conv2.bias"]
    assert entry["dtype"] == "F32" and entry["shape"] == [2]
    begin, end = entry["data_offsets"]
    raw = np.frombuffer(data[8 + n + begin:8 + n + end], dtype="<f4")
    assert np.array_equal(raw, small.update_block.flow_head.conv2.bias.detach().numpy())
    assert header["__metadata__"]["format"] == "riverflow-mfraft"


class _Payload:
    """Unpickling this would create the marker file."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (open, (self.marker, "w"))


@pytest.mark.parametrize("kind", ["pickle", "torch.save"])
def test_a_pickled_file_with_code_is_refused_without_running_it(tmp_path, kind):
    marker = tmp_path / "code-ran"
    path = tmp_path / f"evil-{kind}.safetensors"
    if kind == "pickle":
        path.write_bytes(pickle.dumps({"state_dict": _Payload(str(marker))}, protocol=2))
    else:
        torch.save({"state_dict": _Payload(str(marker))}, str(path))
    assert not marker.exists()
    with pytest.raises(RiverFlowError, match="never opens pickled files"):
        weights_io.load_model(str(path))
    assert not marker.exists()


def test_a_file_from_another_configuration_names_the_differing_keys(tmp_path):
    """Tensors of the full network behind metadata that says 'small'."""
    full = build_mfraft("full")
    meta = {"format": "riverflow-mfraft", "format_version": "1", "config": json.dumps(CONFIGS["small"]),
            "sequence_length": "10"}
    path = tmp_path / "mixed.safetensors"
    weights_io.write_safetensors(path, {f"model.{k}": v for k, v in full.state_dict().items()}, meta)
    with pytest.raises(RiverFlowError) as err:
        weights_io.load_model(str(path))
    text = str(err.value)
    assert "differ in keys" in text and "of another shape" in text
    assert "context_encoder.projection.weight: file (256, 128, 1, 1) vs model (128, 96, 1, 1)" in text
    assert "30 missing" in text and "89 unexpected" in text and "84 of another shape" in text


def test_a_file_lacking_one_tensor_names_exactly_that_key(small, tmp_path):
    state = {f"model.{k}": v for k, v in small.state_dict().items() if k != "fuse_gru.cell.convz.bias"}
    state["model.fuse_gru.cell.extra"] = torch.zeros(1)
    meta = {"format": "riverflow-mfraft", "format_version": "1", "config": json.dumps(CONFIGS["small"])}
    path = tmp_path / "cut.safetensors"
    weights_io.write_safetensors(path, state, meta)
    with pytest.raises(RiverFlowError, match=r"1 missing \(fuse_gru\.cell\.convz\.bias\); "
                                             r"1 unexpected \(fuse_gru\.cell\.extra\)"):
        weights_io.load_model(str(path))


def test_a_foreign_or_missing_file_is_explained(tmp_path):
    junk = tmp_path / "junk.safetensors"
    junk.write_bytes(b"GIF89a" + b"\0" * 64)
    with pytest.raises(RiverFlowError, match="not a safetensors weights file"):
        weights_io.load_model(str(junk))
    with pytest.raises(RiverFlowError, match="does not exist"):
        weights_io.load_model(str(tmp_path / "absent.safetensors"))
    other = tmp_path / "other.safetensors"
    weights_io.write_safetensors(other, {"x": np.zeros(3, np.float32)}, {"format": "something-else"})
    with pytest.raises(RiverFlowError, match="not an MF-RAFT model"):
        weights_io.load_model(str(other))


# --- inference -------------------------------------------------------------------

def test_predict_flow_takes_numpy_frames_and_returns_dx_dy_float32(small):
    gray = (np.random.default_rng(0).random((4, 50, 70)) * 255).astype(np.uint8)
    flow = predict_flow(small, gray, iterations=2)
    assert flow.shape == (2, 50, 70) and flow.dtype == np.float32
    rgb = np.repeat(gray[..., None], 3, axis=-1).astype(np.float32)
    assert np.array_equal(predict_flow(small, rgb, iterations=2), flow)
    with pytest.raises(RiverFlowError, match="at least 2 frames"):
        predict_flow(small, gray[:1])
    with pytest.raises(RiverFlowError, match=r"\(N, height, width\)"):
        predict_flow(small, gray[0])


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has CUDA")
def test_cuda_asked_for_where_there_is_none_gives_a_clear_error(small):
    with pytest.raises(RiverFlowError, match="DEVICE is 'cuda' but .*Choose DEVICE 'cpu' or 'auto'"):
        select_device("cuda")
    with pytest.raises(RiverFlowError, match="DEVICE is 'cuda'"):
        predict_flow(small, np.zeros((2, 64, 64), np.uint8), device="cuda")
    assert select_device("auto").type == "cpu"
    with pytest.raises(RiverFlowError, match="unknown"):
        select_device("tpu")


def test_missing_bundled_weights_say_what_to_do(monkeypatch, tmp_path):
    monkeypatch.setattr(weights_io, "BUNDLED_WEIGHTS", str(tmp_path / "none.safetensors"))
    with pytest.raises(RiverFlowError, match="bundled MF-RAFT weights"):
        weights_io.load_model(None)


def test_default_model_path_is_the_bundled_file_in_models():
    from riverflow.models.inference import default_model_path

    assert default_model_path().endswith(os.path.join("models", "mfraft_bundled.safetensors"))


def test_a_safetensors_header_whose_length_starts_with_byte_0x80_is_not_taken_for_a_pickle(tmp_path):
    """Pickles start with byte 0x80; so does a safetensors file whose header is 128 + 256 k bytes long."""
    path = tmp_path / "w.safetensors"
    for pad in range(0, 400):
        weights_io.write_safetensors(path, {"x": np.arange(3, dtype=np.float32)}, {"pad": "p" * pad})
        if path.read_bytes()[0] == 0x80:
            break
    assert path.read_bytes()[0] == 0x80
    tensors, meta = weights_io.read_safetensors(str(path))
    assert tensors["x"].tolist() == [0.0, 1.0, 2.0] and meta["pad"] == "p" * pad


def test_a_window_too_large_for_the_correlation_volume_is_refused_before_allocating(small):
    from riverflow.models.inference import correlation_bytes

    assert correlation_bytes(512, 512) == 4 * 4096 ** 2 * 4 // 3  # 64 x 64 cells at 1/8 resolution
    with pytest.raises(RiverFlowError, match=r"2048 x 2048 px needs about 21\.3 GiB .*tiles"):
        predict_flow(small, np.zeros((2, 2048, 2048), np.uint8))
