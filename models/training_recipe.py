"""The options of one MF-RAFT training run, defined and checked in one place.

``TrainingRecipe`` is built by riverflow:trainmodel from its parameters, by the
``python -m riverflow.models.train`` command line from its arguments and by the
scripts, and consumed by ``models.training.train``, which also writes it into
the trained model's metadata (``recipe``). Its defaults are the paper's recipe
(section 3.1): AdamW at a fixed 1e-4, 12 refinement iterations, gamma 0.8.

Import-light: no PyTorch here, so the Processing provider can read the choices
without it.
"""

import dataclasses
from typing import Optional, Union

from ..engine.errors import RiverFlowError

#: learning-rate schedules: the paper's fixed rate, or a cosine decay over the run
LR_SCHEDULES = ("constant", "cosine")
#: "compact": 24-bit weights and 8-bit AdamW moments in the checkpoint (models/compact_state.py)
CHECKPOINT_FORMATS = ("exact", "compact")
#: "bf16": forward pass under bf16 autocast (CUDA); the loss and the weights stay float32
PRECISIONS = ("fp32", "bf16")


@dataclasses.dataclass
class TrainingRecipe:
    """Everything but the data folders and the output paths (see ``models.training.train``)."""

    epochs: int
    batch_size: int
    lr: float = 1e-4
    iterations: int = 12
    gamma: float = 0.8
    #: frames per instance; 0 or None: the training datasets' own
    sequence_length: Optional[int] = 10
    #: a name of ``mfraft.CONFIGS`` or a dict; ignored when ``init_model`` gives the configuration
    config: Union[str, dict] = "small"
    device: str = "auto"
    init_model: Optional[str] = None
    seed: int = 0
    crop_size: Optional[int] = None
    augment: bool = True
    steps_per_epoch: Optional[int] = None
    resume: bool = True
    workers: int = 0
    lr_schedule: str = "constant"
    #: None: patch datasets; True or a dict of stream options (models/stream.py)
    stream: Union[None, bool, dict] = None
    precision: str = "fp32"
    time_limit: Optional[float] = None
    checkpoint_format: str = "exact"

    def __post_init__(self):
        self.epochs, self.batch_size, self.iterations = int(self.epochs), int(self.batch_size), int(self.iterations)

    def validate(self):
        """Raise RiverFlowError naming the parameter and the fix for the first value out of range."""
        for name, value, least in (("EPOCHS", self.epochs, 1), ("BATCH_SIZE", self.batch_size, 1),
                                   ("ITERATIONS", self.iterations, 1)):
            if value < least:
                raise RiverFlowError(f"{name} must be at least {least}, got {value}.")
        if not self.lr > 0:
            raise RiverFlowError(f"LEARNING_RATE must be positive, got {self.lr}.")
        if self.lr_schedule not in LR_SCHEDULES:
            raise RiverFlowError(f"LR_SCHEDULE '{self.lr_schedule}' is unknown; choose {' or '.join(LR_SCHEDULES)}.")
        if not 0 < self.gamma <= 1:
            raise RiverFlowError(f"GAMMA must lie in (0, 1], got {self.gamma} (the paper uses 0.8).")
        if self.precision not in PRECISIONS:
            raise RiverFlowError(f"PRECISION '{self.precision}' is unknown; choose {' or '.join(PRECISIONS)}.")
        if self.checkpoint_format not in CHECKPOINT_FORMATS:
            raise RiverFlowError(f"CHECKPOINT_FORMAT '{self.checkpoint_format}' is unknown; choose "
                                 f"{' or '.join(CHECKPOINT_FORMATS)}.")
        if self.stream and not self.steps_per_epoch:
            raise RiverFlowError("Training on the synthetic stream needs STEPS_PER_EPOCH (the stream has no end).")
        return self
