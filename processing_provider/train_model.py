"""riverflow:trainmodel: train MF-RAFT on patch datasets (paper section 3.1).

Thin skin over :func:`..models.training.train`, the engine the command line
``python3 -m riverflow.models.train`` also runs (that one also under torchrun).
"""

from qgis.core import (
    QgsProcessingOutputFile,
    QgsProcessingOutputNumber,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFile,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterNumber,
)

from ..engine.errors import RiverFlowError
from ..models.training_recipe import LR_SCHEDULES, PRECISIONS, TrainingRecipe  # torch-free: safe without PyTorch
from .base import RiverFlowAlgorithm

DEVICES = ["auto", "cpu", "cuda"]
CONFIG_NAMES = ["small", "full"]

HELP = """<p>Trains the multi-frame RAFT network (MF-RAFT: a Fuse-GRU fuses the per-frame features of N frames before the correlation volume, paper section 2.3) on patch datasets written by riverflow:extractpatches, with the paper's recipe (section 3.1): masked RAFT sequence loss over the refinement iterations with weights GAMMA^(n-1-i), AdamW with a fixed learning rate, gradient clipping at a global norm of 1.0. Only valid pixels (water inside the reference and the footprint) count.</p>
<p><b>Training data</b> (TRAIN_DATA): one or more patch dataset folders (OUTPUT_DIR of riverflow:extractpatches), separated by commas; not needed with STREAM.<br>
<b>Synthetic stream</b> (STREAM): train on instances generated on the fly by the synthetic survey engine instead (every preset, the bundled weights' domain randomisation, FEM supervision with its model error, rotated multi-resolution multi-stride patches; no files, no GDAL), new worlds for every batch, seeded so that a run is reproducible and resumes exactly. STEPS_PER_EPOCH is then required. Without VALIDATION_DATA the stream's own validation worlds (48 instances) are used.<br>
<b>Stream patch size</b> (STREAM_PATCH_SIZE): px of the stream's instances (96, the bundled weights'); CROP_SIZE crops them.<br>
<b>Data workers</b> (WORKERS): processes that read or generate the data beside the training (0 = in the training process). Each stream worker makes whole worlds on one core; on a machine with free cores 2-4 workers keep the network fed (on a shared CPU, 1).<br>
<b>Precision</b> (PRECISION): 0 fp32, 1 bf16 (the forward pass under bf16 autocast on a CUDA GPU; loss and weights stay float32).<br>
<b>Validation data</b> (VALIDATION_DATA, optional): folders of other surveys (split by survey, never by instance, to avoid leakage); empty = no validation (NaN in the log).<br>
<b>Epochs</b> (EPOCHS): passes over the training data (paper: 100).<br>
<b>Batch size</b> (BATCH_SIZE): instances per optimisation step.<br>
<b>Learning rate</b> (LEARNING_RATE): AdamW step size (paper: 1e-4, fixed).<br>
<b>Learning-rate schedule</b> (LR_SCHEDULE): 0 constant (the paper's fixed rate) or 1 cosine (from LEARNING_RATE down to 1 % of it at the last step, along half a cosine; with an initial model the schedule starts again). Cosine settles the validation error at the end of a run; the bundled weights were annealed this way after their constant-rate stage.<br>
<b>Iterations</b> (ITERATIONS): recurrent refinement steps per forward pass (paper: 12).<br>
<b>Gamma</b> (GAMMA): decay of the sequence-loss weights over the iterations, in (0, 1] (paper: 0.8).<br>
<b>Sequence length</b> (SEQUENCE_LENGTH): frames per instance N >= 2 fed to the network; longer instances are cut from their start, shorter ones right-padded with their last frame (paper: 10). N = 2 trains plain two-frame RAFT, the ablation baseline.<br>
<b>Device</b> (DEVICE): 0 auto (a CUDA GPU when there is one, else the CPU), 1 cpu, 2 cuda.<br>
<b>Initial model</b> (INIT_MODEL, optional): a .safetensors model to fine-tune (for example the bundled weights, models/mfraft_bundled.safetensors); its configuration is kept and CONFIGURATION is ignored.<br>
<b>Seed</b> (SEED): fixes initial weights, shuffling and augmentation: the same inputs give the same weights.<br>
<b>Configuration</b> (CONFIGURATION): 0 small (1.29 M parameters, practical on a CPU) or 1 full (8.8 M parameters, RAFT's full size plus the Fuse-GRU; use a GPU).<br>
<b>Crop size</b> (CROP_SIZE): train on random square crops of this many px, validate on centre crops (0 = whole patches). 128-192 px keeps CPU training practical.<br>
<b>Domain randomisation</b> (AUGMENT): random flips and quarter turns applied to images AND vectors, time reversal, brightness, contrast, gamma, noise and blur, so that the model learns motion rather than one river's look.<br>
<b>Steps per epoch</b> (STEPS_PER_EPOCH): at most this many batches per epoch, a random subset (0 = all instances).<br>
<b>Resume</b> (RESUME): continue after the last completed epoch when the checkpoint of OUTPUT_MODEL exists (written after every epoch as &lt;name&gt;.checkpoint.safetensors beside it). Raise EPOCHS to train on. Off = start over.<br>
<b>Output model</b> (OUTPUT_MODEL): the trained weights, safetensors (no pickle), with the configuration, sequence length, training data, recipe and final metrics in its metadata; use it as MODEL in riverflow:estimatevelocity.<br>
<b>Training log</b> (OUTPUT_LOG): CSV, one row per epoch: train/validation loss, EPE (px per step), AAE (deg, Eq. 11), FL (% of valid pixels with EPE &gt; 3 px and &gt; 5 % of the reference), seconds; and a PNG of the curves beside it (like the paper's Figure 7).</p>
<p>Outputs are written only when training finishes; a cancelled run keeps the checkpoint of its last completed epoch, from which the next run resumes. For data-parallel training on several GPUs or machines use the command line under torchrun (models/README.md).</p>"""


class TrainModelAlgorithm(RiverFlowAlgorithm):
    group_key = "learning"
    extra_requirements = ("torch",)  # matplotlib only for the PNG, skipped without it

    def name(self):
        return "trainmodel"

    def displayName(self):
        return "Train MF-RAFT model"

    def shortHelpString(self):
        return HELP

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterFile(
            "TRAIN_DATA", "Training patch datasets (folders, comma separated)",
            behavior=QgsProcessingParameterFile.Folder, optional=True))
        self.addParameter(QgsProcessingParameterFile(
            "VALIDATION_DATA", "Validation patch datasets (folders, comma separated)",
            behavior=QgsProcessingParameterFile.Folder, optional=True))
        integer, double = QgsProcessingParameterNumber.Integer, QgsProcessingParameterNumber.Double
        self.addParameter(QgsProcessingParameterNumber("EPOCHS", "Epochs", integer, 10, minValue=1))
        self.addParameter(QgsProcessingParameterNumber("BATCH_SIZE", "Batch size", integer, 4, minValue=1))
        self.addParameter(QgsProcessingParameterNumber(
            "LEARNING_RATE", "Learning rate (AdamW)", double, 1e-4, minValue=1e-9, maxValue=1.0))
        self.addParameter(QgsProcessingParameterNumber(
            "ITERATIONS", "Refinement iterations", integer, 12, minValue=1, maxValue=64))
        self.addParameter(QgsProcessingParameterNumber(
            "GAMMA", "Sequence-loss decay gamma", double, 0.8, minValue=0.01, maxValue=1.0))
        self.addParameter(QgsProcessingParameterNumber(
            "SEQUENCE_LENGTH", "Sequence length N (frames)", integer, 10, minValue=2))
        self.addParameter(QgsProcessingParameterEnum("DEVICE", "Device", DEVICES, defaultValue=0))
        self.addParameter(QgsProcessingParameterFile(
            "INIT_MODEL", "Initial model to fine-tune", extension="safetensors", optional=True))
        self.addParameter(QgsProcessingParameterNumber("SEED", "Random seed", integer, 0))
        self.addParameter(QgsProcessingParameterEnum(
            "CONFIGURATION", "Network configuration", CONFIG_NAMES, defaultValue=0, optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            "CROP_SIZE", "Training crop size (px, 0 = whole patch)", integer, 0, minValue=0, optional=True))
        self.addParameter(QgsProcessingParameterBoolean(
            "AUGMENT", "Domain randomisation", True, optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            "STEPS_PER_EPOCH", "Batches per epoch (0 = all)", integer, 0, minValue=0, optional=True))
        self.addParameter(QgsProcessingParameterEnum(
            "LR_SCHEDULE", "Learning-rate schedule", list(LR_SCHEDULES), defaultValue=0, optional=True))
        self.addParameter(QgsProcessingParameterBoolean(
            "RESUME", "Resume from the checkpoint of the output model", True, optional=True))
        self.addParameter(QgsProcessingParameterBoolean(
            "STREAM", "Train on the synthetic stream (no training data files)", False, optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            "STREAM_PATCH_SIZE", "Stream patch size (px)", integer, 96, minValue=32, optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            "WORKERS", "Data worker processes", integer, 0, minValue=0, optional=True))
        self.addParameter(QgsProcessingParameterEnum(
            "PRECISION", "Precision", list(PRECISIONS), defaultValue=0, optional=True))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_MODEL", "Trained model", "MF-RAFT weights (*.safetensors)"))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_LOG", "Training log", "CSV files (*.csv)"))
        self.addOutput(QgsProcessingOutputFile("OUTPUT_CURVES", "Training curves (PNG)"))
        self.addOutput(QgsProcessingOutputFile("CHECKPOINT", "Checkpoint (resume)"))
        for name, label in (("EPOCHS_DONE", "Epochs trained"), ("TRAIN_LOSS", "Final training loss"),
                            ("VAL_LOSS", "Final validation loss (masked L1, px)"),
                            ("VAL_EPE", "Final validation EPE (px per step)"),
                            ("VAL_AAE", "Final validation AAE (deg)"), ("VAL_FL", "Final validation FL (%)")):
            self.addOutput(QgsProcessingOutputNumber(name, label))

    def run_step(self, parameters, context, feedback):
        from ..models.training import train

        init_model = self.parameterAsFile(parameters, "INIT_MODEL", context) or None
        config_index = self.parameterAsEnum(parameters, "CONFIGURATION", context)
        output_model = self.parameterAsFileOutput(parameters, "OUTPUT_MODEL", context)
        output_log = self.parameterAsFileOutput(parameters, "OUTPUT_LOG", context)
        stream = self.parameterAsBool(parameters, "STREAM", context)
        train_data = self.parameterAsFile(parameters, "TRAIN_DATA", context) or ""
        if not stream and not train_data.strip(" ,"):
            raise RiverFlowError("No TRAIN_DATA given. Give patch dataset folders (riverflow:extractpatches), or "
                                 "set STREAM to train on the synthetic stream.")
        recipe = TrainingRecipe(
            epochs=self.parameterAsInt(parameters, "EPOCHS", context),
            batch_size=self.parameterAsInt(parameters, "BATCH_SIZE", context),
            lr=self.parameterAsDouble(parameters, "LEARNING_RATE", context),
            iterations=self.parameterAsInt(parameters, "ITERATIONS", context),
            gamma=self.parameterAsDouble(parameters, "GAMMA", context),
            sequence_length=self.parameterAsInt(parameters, "SEQUENCE_LENGTH", context),
            config=CONFIG_NAMES[config_index],
            device=DEVICES[self.parameterAsEnum(parameters, "DEVICE", context)],
            init_model=init_model,
            seed=self.parameterAsInt(parameters, "SEED", context),
            crop_size=self.parameterAsInt(parameters, "CROP_SIZE", context) or None,
            augment=self.parameterAsBool(parameters, "AUGMENT", context),
            steps_per_epoch=self.parameterAsInt(parameters, "STEPS_PER_EPOCH", context) or None,
            resume=self.parameterAsBool(parameters, "RESUME", context),
            lr_schedule=LR_SCHEDULES[self.parameterAsEnum(parameters, "LR_SCHEDULE", context)],
            stream={"patch_size": self.parameterAsInt(parameters, "STREAM_PATCH_SIZE", context) or 96}
            if stream else None,
            workers=self.parameterAsInt(parameters, "WORKERS", context),
            precision=PRECISIONS[self.parameterAsEnum(parameters, "PRECISION", context)])
        result = train(train_data, self.parameterAsFile(parameters, "VALIDATION_DATA", context) or "",
                       output_model, output_log, recipe=recipe, progress=self.progress(feedback))
        m = result["metrics"]
        return {"OUTPUT_MODEL": result["output_model"], "OUTPUT_LOG": result["output_log"],
                "OUTPUT_CURVES": result["curves"], "CHECKPOINT": result["checkpoint"],
                "EPOCHS_DONE": len(result["rows"]), "TRAIN_LOSS": m.get("train_loss"),
                "VAL_LOSS": m.get("val_loss"), "VAL_EPE": m.get("val_epe"), "VAL_AAE": m.get("val_aae"),
                "VAL_FL": m.get("val_fl")}
