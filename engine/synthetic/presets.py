"""Survey presets: every knob of the synthetic survey, with the values of each preset.

A preset is a :class:`SurveyParameters`; :func:`resolve_parameters` applies
keyword overrides (the domain-randomisation options used to generate MF-RAFT
training data: texture style, lighting, noise, blur, scale) and refuses
unknown or out-of-range values with a message that names the valid ones.

Lengths in metres, speeds in m/s, times in seconds, angles in degrees.
"""

import dataclasses

from ..errors import RiverFlowError

#: tracer rendering styles (domain randomisation): Gaussian blobs, saturated
#: foam discs, fine speckle, or a random mix per tracer
TEXTURE_STYLES = ("blobs", "foam", "speckle", "mixed")


@dataclasses.dataclass(frozen=True)
class SurveyParameters:
    name: str = "moderate"
    # --- reach geometry (local frame: x downstream along the reach axis, y to the left)
    reach_length: float = 60.0          # m, length of the modelled reach (mesh, truth)
    width: float = 9.0                  # m, mean water-surface width
    width_variation: float = 0.08       # relative amplitude of width changes along the reach
    meander_amplitude: float = 1.2      # m, lateral amplitude of the centreline
    meander_wavelength: float = 45.0    # m
    axis_azimuth: float = 70.0          # deg clockwise from north: the direction the water flows
    mean_speed: float = 0.5             # m/s, mean surface speed across the section
    thalweg_shift: float = 0.25         # fraction of the half width the thalweg moves in bends
    max_depth: float = 1.0              # m, at the thalweg
    bank_height: float = 0.3            # m, bank top above the water surface
    bank_width: float = 6.0             # m, modelled land strip on each side
    water_level: float = 100.0          # m, water-surface elevation (vertical datum of the GCP z)
    emergent_boulders: int = 2
    submerged_boulders: int = 3
    boulder_radius: tuple = (0.3, 0.55)  # m, range
    wake_stretch: float = 3.0           # downstream / upstream length of the slow zone round a boulder
    # --- camera and video
    image_width: int = 1920
    image_height: int = 1080
    fps: float = 30.0
    duration: float = 5.0               # s
    gsd: float = 0.015                  # m/px at the image centre (sets the flying height)
    horizontal_fov: float = 70.0        # deg
    tilt: float = 12.0                  # deg off nadir, looking across the river
    dist_coeffs: tuple = (-0.06, 0.015, 0.0004, -0.0003, 0.0)  # OpenCV k1 k2 p1 p2 k3
    jitter: float = 0.4                 # px, scale of the camera shake (rotation) relative to frame 0
    # --- water-surface texture
    texture_style: str = "mixed"
    tracer_density: float = 1.5         # tracers per m2 of water
    tracer_size: tuple = (0.03, 0.10)   # m, range of the blob standard deviation
    tracer_contrast: tuple = (0.10, 0.35)  # range of |intensity| (0..1 of full scale)
    bright_tracer_fraction: float = 0.7  # foam (bright) versus debris (dark)
    tracer_lifetime: float = 6.0        # s, mean; tracers fade in and out
    ripple_contrast: float = 0.03       # intensity of ripples drifting with the flow
    ripple_size: float = 0.25           # m, ripple scale
    bed_visibility: float = 0.5         # 0..1, how much of the bed shows through shallow water
    glint_rate: float = 0.0             # glints per m2 of water per second
    glint_intensity: float = 0.8
    illumination_change: float = 0.06   # relative amplitude of slow brightness change
    cloud_shadow: float = 0.08          # relative depth of drifting cloud shadows
    noise_sigma: float = 2.0            # sensor noise, grey levels (0..255)
    blur_sigma: float = 0.0             # px, optical blur of the final frames
    vignetting: float = 0.15            # relative darkening in the image corners
    jpeg_quality: int = 0               # extra JPEG round trip per frame (0 = off); mp4v compresses anyway
    water_colour: tuple = (88, 96, 78)  # RGB of deep water
    # --- FEM model, field campaign, truth raster
    fem_error: bool = True              # add a smooth model error to the mesh velocities
    fem_bias: float = 0.04              # relative magnitude bias, at most (0.2 to 1 x this, mean 0.6 x)
    fem_rotation: float = 3.0           # deg, rotation, at most (varies in space between -/+ this)
    mesh_spacing: float = 0.5           # m, node spacing in mid-channel (denser at banks and boulders)
    field_points: int = 25
    field_speed_noise: float = 0.01     # m/s, instrument noise (1 sigma) of the speed
    field_direction_noise: float = 2.0  # deg, 1 sigma
    gcp_per_bank: int = 3
    gcp_size: float = 0.5               # m, side of the square chequered marker
    truth_resolution: float = 0.0       # m/px of true_velocity.tif; 0 = about the GSD, rounded

    @property
    def frame_count(self):
        return max(2, int(round(self.duration * self.fps)))


PRESETS = {
    "calm": SurveyParameters(
        name="calm", width=10.0, mean_speed=0.2, thalweg_shift=0.15, max_depth=0.8,
        emergent_boulders=0, submerged_boulders=1, tilt=0.0, jitter=0.3,
        tracer_density=0.6, tracer_contrast=(0.05, 0.15), ripple_contrast=0.012,
        bed_visibility=0.6, illumination_change=0.04, noise_sigma=1.5,
        dist_coeffs=(-0.04, 0.01, 0.0, 0.0, 0.0)),
    "moderate": SurveyParameters(),
    "fast": SurveyParameters(
        name="fast", width=11.0, mean_speed=0.95, thalweg_shift=0.3, max_depth=1.4,
        emergent_boulders=3, submerged_boulders=4, boulder_radius=(0.35, 0.6), tilt=25.0,
        gsd=0.018, tracer_density=2.0, ripple_contrast=0.05, ripple_size=0.35, glint_rate=0.6,
        bed_visibility=0.2, noise_sigma=3.0, jitter=0.6, tracer_lifetime=4.0,
        dist_coeffs=(-0.09, 0.03, 0.0006, -0.0004, -0.004)),
    "low_texture": SurveyParameters(
        name="low_texture", mean_speed=0.4, emergent_boulders=1, submerged_boulders=1, tilt=0.0,
        tracer_density=0.08, tracer_contrast=(0.04, 0.12), ripple_contrast=0.008, bed_visibility=0.3,
        illumination_change=0.08, noise_sigma=2.5),
    "small": SurveyParameters(
        name="small", reach_length=20.0, width=4.0, meander_amplitude=0.4, meander_wavelength=18.0,
        mean_speed=0.4, max_depth=0.5, bank_width=3.0, emergent_boulders=1, submerged_boulders=1,
        boulder_radius=(0.14, 0.18), wake_stretch=2.5, image_width=256, image_height=160, fps=10.0, duration=1.2,
        gsd=0.05, tilt=10.0, jitter=0.2, tracer_density=2.5, tracer_size=(0.06, 0.11),
        ripple_size=0.3, mesh_spacing=0.3, field_points=12, gcp_per_bank=3, gcp_size=0.4,
        dist_coeffs=(-0.05, 0.01, 0.0, 0.0, 0.0)),
}


def preset_names():
    return list(PRESETS)


_RANGES = {
    "width": (0.5, 500.0), "mean_speed": (0.0, 10.0), "duration": (0.01, 3600.0), "fps": (1.0, 240.0),
    "gsd": (0.001, 1.0), "tilt": (0.0, 60.0), "horizontal_fov": (10.0, 150.0),
    "image_width": (16, 10000), "image_height": (16, 10000), "tracer_density": (0.0, 1000.0),
    "bed_visibility": (0.0, 1.0), "bright_tracer_fraction": (0.0, 1.0), "jpeg_quality": (0, 100),
    "noise_sigma": (0.0, 100.0), "blur_sigma": (0.0, 20.0), "thalweg_shift": (0.0, 0.6),
    "reach_length": (1.0, 10000.0), "tracer_lifetime": (0.05, 1e6), "mesh_spacing": (0.01, 100.0),
    "vignetting": (0.0, 0.9), "wake_stretch": (1.0, 10.0), "field_points": (0, 100000),
}


def resolve_parameters(preset="moderate", **overrides):
    """The preset's parameters with ``overrides`` applied (validated)."""
    if isinstance(preset, SurveyParameters):
        base = preset
    else:
        key = str(preset).strip().lower()
        if key not in PRESETS:
            raise RiverFlowError(f"Unknown survey preset '{preset}'. Choose one of: {', '.join(PRESETS)}.")
        base = PRESETS[key]
    fields = {f.name: f for f in dataclasses.fields(SurveyParameters)}
    clean = {}
    for name, value in overrides.items():
        if name not in fields:
            raise RiverFlowError(
                f"Unknown survey option '{name}'. Valid options: {', '.join(sorted(fields))}.")
        default = getattr(base, name)
        if isinstance(default, tuple):
            value = tuple(float(x) for x in value)
            if len(value) != len(default):
                raise RiverFlowError(f"Survey option {name} needs {len(default)} numbers, got {len(value)}.")
        elif isinstance(default, bool):
            value = bool(value)
        elif isinstance(default, int):
            value = int(value)
        elif isinstance(default, float):
            value = float(value)
        if name in _RANGES and not (_RANGES[name][0] <= value <= _RANGES[name][1]):
            lo, hi = _RANGES[name]
            raise RiverFlowError(f"Survey option {name}={value} is outside the supported range {lo}..{hi}.")
        clean[name] = value
    params = dataclasses.replace(base, **clean)
    if params.texture_style not in TEXTURE_STYLES:
        raise RiverFlowError(f"Unknown texture_style '{params.texture_style}'. "
                             f"Choose one of: {', '.join(TEXTURE_STYLES)}.")
    if params.boulder_radius[0] > params.boulder_radius[1] or params.tracer_size[0] > params.tracer_size[1]:
        raise RiverFlowError("Ranges (boulder_radius, tracer_size) must be given as (minimum, maximum).")
    return params


def randomised_appearance(seed, preset="moderate"):
    """Random look of a survey (domain randomisation for MF-RAFT training data).

    Returns ``create_survey`` overrides that change how the water and the
    picture look (texture style and density, tracer size and contrast,
    ripples, bed visibility, light, glints, noise, blur, compression,
    colours, ground resolution, view angle) but not the river, so a network
    trained on many of them learns the motion, not our renderer's look.
    The ground resolution is drawn relative to the preset's (0.8 to 1.45 x).
    """
    import numpy as np

    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x5EED]))
    lo = float(rng.uniform(0.015, 0.05))
    c_lo = float(rng.uniform(0.03, 0.2))
    water = rng.uniform([40, 50, 40], [130, 130, 110])
    return {
        "texture_style": str(rng.choice(TEXTURE_STYLES)),
        "tracer_density": float(np.exp(rng.uniform(np.log(0.1), np.log(4.0)))),
        "tracer_size": (lo, float(lo * rng.uniform(1.2, 3.5))),
        "tracer_contrast": (c_lo, float(c_lo * rng.uniform(1.2, 3.0))),
        "bright_tracer_fraction": float(rng.uniform(0.2, 1.0)),
        "tracer_lifetime": float(rng.uniform(1.5, 10.0)),
        "ripple_contrast": float(rng.uniform(0.0, 0.08)),
        "ripple_size": float(rng.uniform(0.12, 0.5)),
        "bed_visibility": float(rng.uniform(0.0, 0.9)),
        "glint_rate": float(rng.choice([0.0, rng.uniform(0.05, 1.0)])),
        "glint_intensity": float(rng.uniform(0.4, 1.0)),
        "illumination_change": float(rng.uniform(0.0, 0.15)),
        "cloud_shadow": float(rng.uniform(0.0, 0.25)),
        "noise_sigma": float(rng.uniform(0.5, 6.0)),
        "blur_sigma": float(rng.choice([0.0, rng.uniform(0.3, 1.5)])),
        "vignetting": float(rng.uniform(0.0, 0.35)),
        "jpeg_quality": int(rng.choice([0, int(rng.integers(40, 95))])),
        "water_colour": tuple(float(c) for c in water),
        "gsd": float(resolve_parameters(preset).gsd * rng.uniform(0.8, 1.45)),
        "tilt": float(rng.uniform(0.0, 25.0)),
        "jitter": float(rng.uniform(0.0, 1.0)),
    }


#: presets of the MF-RAFT training surveys (file-based recipe and on-the-fly stream), in this order: the
#: order enters the randomisation seed of :func:`training_randomisation`
TRAINING_PRESETS = ("calm", "moderate", "fast", "low_texture", "small")
#: clip of the big presets in training (the ``small`` preset keeps its 256 x 160 px at 10 fps)
TRAINING_CLIP = {"image_width": 640, "image_height": 480, "duration": 1.2}
TRAINING_SMALL_CLIP = {"duration": 2.4}
#: GSD range of the big presets at 640 px (their 1920 px default is 0.015-0.018 m/px)
TRAINING_GSD_RANGE = (0.028, 0.038)


def training_randomisation(preset, seed):
    """Domain randomisation of one MF-RAFT training or validation survey (models/README.md, "Data").

    ``create_survey`` / ``build_world`` overrides drawn from ``(seed, preset)``:
    texture style, tracer density x0.6-1.6, contrast x0.7-1.5, size x0.8-1.3,
    flow direction (reach azimuth 0-360 deg), illumination change, cloud
    shadow, glints (1 in 3), vignetting, bed visibility, water colour +-25,
    sensor noise, optical blur (1 in 2), JPEG round trip (1 in 3), the clip
    size and the ground sampling distance (scale).
    """
    import numpy as np

    base = PRESETS[preset]
    rng = np.random.default_rng([seed, TRAINING_PRESETS.index(preset), 7])
    density = float(base.tracer_density * rng.uniform(0.6, 1.6))
    c0, c1 = base.tracer_contrast
    k = float(rng.uniform(0.7, 1.5))
    s0, s1 = base.tracer_size
    ks = float(rng.uniform(0.8, 1.3))
    ov = {
        "texture_style": str(rng.choice(TEXTURE_STYLES)),
        "tracer_density": round(density, 4),
        "tracer_contrast": (round(min(c0 * k, 0.9), 4), round(min(c1 * k, 0.95), 4)),
        "tracer_size": (round(s0 * ks, 4), round(s1 * ks, 4)),
        "axis_azimuth": round(float(rng.uniform(0.0, 360.0)), 2),
        "illumination_change": round(float(rng.uniform(0.0, 0.12)), 4),
        "cloud_shadow": round(float(rng.uniform(0.0, 0.2)), 4),
        "glint_rate": round(float(rng.choice([0.0, 0.0, rng.uniform(0.1, 0.8)])), 4),
        "vignetting": round(float(rng.uniform(0.0, 0.3)), 4),
        "bed_visibility": round(float(rng.uniform(0.1, 0.7)), 4),
        "noise_sigma": round(float(rng.uniform(0.5, 5.0)), 3),
        "blur_sigma": round(float(rng.choice([0.0, rng.uniform(0.3, 1.2)])), 3),
        "jpeg_quality": int(rng.choice([0, 0, int(rng.integers(60, 95))])),
        "water_colour": tuple(int(x) for x in np.clip(np.array(base.water_colour) + rng.integers(-25, 26, 3),
                                                      20, 235)),
    }
    if preset == "small":
        ov.update(TRAINING_SMALL_CLIP)
        ov["gsd"] = round(float(base.gsd * rng.uniform(0.9, 1.1)), 4)
    else:
        ov.update(TRAINING_CLIP)
        ov["gsd"] = round(float(rng.uniform(*TRAINING_GSD_RANGE)), 4)
    return ov
