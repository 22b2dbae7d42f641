"""MF-RAFT and 2-frame RAFT through ``models.inference``.

``models.inference`` (the network package) provides
``load_model(path, device) -> (model, metadata)`` (or ``models.weights`` does),
``predict_flow(model,
frames (N, H, W) 0..255, iterations, device) -> (2, H, W)`` in px per frame
step, ``default_model_path()`` and ``select_device(name)``. MF-RAFT feeds
the whole window (the Fuse-GRU fuses the per-frame features before the
correlation volume, paper Fig. 3); RAFT (2 frames) is the same network family
fed two frames at a time, the window's field being the mean over its pairs.

Orientation averaging (``symmetries`` 4 or 8): the window is also run
mirrored left-right, top-bottom and both (and, with 8, transposed in each of
those ways), every flow is mapped back (mirroring x negates dx, transposing
swaps dx and dy) and the results are averaged. Physics does not care which way
the drone faced; a network trained on a small budget does: on the `small`
synthetic survey its median error ranged 0.062-0.097 m/s over the eight
orientations of the same footage and its median speed 0.80-1.00 of the truth,
while the 4-flip average gave 0.060 m/s (8: 0.062) whatever the orientation.
"""

import os

import numpy as np

from ..errors import MissingDependencyError, RiverFlowError


def inference_module():
    """``models.inference``, or a clear error naming what is missing."""
    try:
        import torch  # noqa: F401
    except Exception as err:  # noqa: BLE001
        raise MissingDependencyError(
            "MF-RAFT and RAFT need PyTorch, which this Python cannot import "
            f"({err}). Install python3-torch (Debian/Ubuntu) or 'pip install torch' into QGIS's Python, "
            "or choose METHOD LSPIV, Farneback or DIS.") from err
    from ...models import inference

    return inference


#: orientation-averaging choices: passes -> (mirror x, mirror y, transpose) of each pass
SYMMETRY_PASSES = {
    1: ((False, False, False),),
    4: ((False, False, False), (True, False, False), (False, True, False), (True, True, False)),
    8: tuple((fx, fy, t) for t in (False, True) for fx, fy in ((False, False), (True, False), (False, True),
                                                                (True, True))),
}


def transform_frames(frames, mirror_x, mirror_y, transpose):
    """Frames (N, H, W[, C]) seen in another orientation (transpose first, then the mirrors)."""
    if transpose:
        frames = np.swapaxes(frames, 1, 2)
    if mirror_x:
        frames = frames[:, :, ::-1]
    if mirror_y:
        frames = frames[:, ::-1]
    return np.ascontiguousarray(frames)


def flow_back(flow, mirror_x, mirror_y, transpose):
    """Inverse of :func:`transform_frames` for a flow (2, h, w) [dx right, dy down] found on them."""
    dx, dy = flow[0], flow[1]
    if mirror_y:
        dx, dy = dx[::-1], -dy[::-1]
    if mirror_x:
        dx, dy = -dx[:, ::-1], dy[:, ::-1]
    if transpose:
        dx, dy = dy.T, dx.T
    return np.stack([dx, dy])


class NetworkFlow:
    """A loaded network, called on one window of frames."""

    def __init__(self, model_path=None, device="auto", iterations=12, pairwise=False, symmetries=1):
        if int(symmetries) not in SYMMETRY_PASSES:
            raise RiverFlowError(f"Orientation averaging with {symmetries} passes is not offered; choose 1, 4 or 8.")
        self.passes = SYMMETRY_PASSES[int(symmetries)]
        self.inference = inference_module()
        if iterations < 1:
            raise RiverFlowError(f"ITERATIONS is {iterations}; give 1 or more refinement iterations (12 as trained).")
        self.iterations = int(iterations)
        self.pairwise = pairwise
        try:
            self.device = self.inference.select_device(device)
        except RiverFlowError:
            raise
        except Exception as err:  # noqa: BLE001 (torch raises many kinds)
            raise RiverFlowError(f"DEVICE '{device}' cannot be used here ({err}). Choose auto or cpu.") from err
        if model_path:
            path = model_path
        elif pairwise and hasattr(self.inference, "default_two_frame_model_path"):
            path = self.inference.default_two_frame_model_path()
        else:
            path = self.inference.default_model_path()
        if not path or not os.path.isfile(path):
            if model_path:
                raise RiverFlowError(f"MODEL file not found: {model_path}. Choose an existing .safetensors file "
                                     "written by riverflow:trainmodel, or leave MODEL empty for the bundled weights.")
            raise RiverFlowError(f"The bundled MF-RAFT weights are missing ({path}). Reinstall the plugin, or "
                                 "give a MODEL file written by riverflow:trainmodel.")
        self.path = path
        # the shipped weights: the training range the velocity log advises on is theirs, not other weights'
        shipped = [self.inference.default_model_path()]
        if hasattr(self.inference, "default_two_frame_model_path"):
            shipped.append(self.inference.default_two_frame_model_path())
        self.shipped = os.path.realpath(path) in {os.path.realpath(p) for p in shipped if p}
        load_model = getattr(self.inference, "load_model", None)
        if load_model is None:  # the loader lives beside the weights format
            from ...models.weights import load_model
        try:
            self.model, self.metadata = load_model(path, device=self.device)
        except RiverFlowError:
            raise
        except Exception as err:  # noqa: BLE001 (a foreign file can fail in any way inside torch.load)
            raise RiverFlowError(
                f"MODEL {path} is not RiverFlow MF-RAFT weights ({type(err).__name__}: {err}). Choose a .safetensors "
                "file written by riverflow:trainmodel, or leave MODEL empty for the bundled weights.") from err
        metadata = self.metadata if isinstance(self.metadata, dict) else {}
        try:
            self.sequence_length = int(metadata["sequence_length"])
        except (KeyError, TypeError, ValueError) as err:
            raise RiverFlowError(
                f"MODEL {path} does not state the sequence length it was trained for (metadata: "
                f"{sorted(metadata)}). Re-export it with riverflow:trainmodel.") from err

    @property
    def preferred_tile_size(self):
        """Tile size (px) for this model: its training patch size rounded up to a multiple of 32,
        with a third more for context (128 px for the bundled weights' 96 px patches); 512 px
        when the weights do not say."""
        metadata = self.metadata if isinstance(self.metadata, dict) else {}
        patch = None
        training = metadata.get("training_data")
        if isinstance(training, dict):
            patch = (training.get("patches") or {}).get("patch_size")
        if not patch:
            return 512
        return int(max(64, -(-int(round(4 * float(patch) / 3)) // 32) * 32))

    def __call__(self, frames):
        frames = np.asarray(frames, dtype=np.float32)
        if len(self.passes) == 1:
            return self._flow(frames)
        total = None
        for orientation in self.passes:
            flow = flow_back(self._flow(transform_frames(frames, *orientation)), *orientation)
            total = flow if total is None else total + flow
        return (total / len(self.passes)).astype(np.float32)

    def _flow(self, frames):
        if not self.pairwise:
            return np.asarray(self.inference.predict_flow(self.model, frames, self.iterations, self.device),
                              dtype=np.float32)
        acc = None
        for k in range(len(frames) - 1):
            flow = np.asarray(self.inference.predict_flow(self.model, frames[k:k + 2], self.iterations,
                                                          self.device), dtype=np.float32)
            acc = flow if acc is None else acc + flow
        return acc / (len(frames) - 1)
