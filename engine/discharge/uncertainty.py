"""Discharge interval by Monte Carlo over the velocity index and the surface velocity.

Two sources are propagated, each sample drawing both:

* ``alpha`` uniform in the section's range (default 0.8-0.9: the ratio of
  depth-averaged to surface velocity is not measured; a uniform draw is the
  plain statement "somewhere in this range");
* the measured surface velocity, normal component ``v_n + e * std_n`` with
  ``std_n = speed_std * |v_n| / speed`` (the speed spread projected on the
  normal) and ``e`` standard normal. ``correlation`` sets how the errors of
  the verticals relate: 1 = one common error for the whole section (a bias of
  the velocimetry, the conservative default), 0 = independent verticals
  (pure noise, which averages out across the section).

Filled verticals follow the measured ones through the section's fill matrix,
so the fill inherits the perturbation. The seed makes the interval
reproducible.
"""

import dataclasses

import numpy as np

from ..errors import RiverFlowError


@dataclasses.dataclass
class DischargeInterval:
    low: float
    high: float
    median: float
    std: float
    confidence: float  # percent, e.g. 90 for 5-95 %
    samples: int
    seed: int
    sources: str       # what was propagated, in words

    @property
    def percentiles(self):
        tail = (100.0 - self.confidence) / 2.0
        return tail, 100.0 - tail

    def describe(self):
        lo, hi = self.percentiles
        return (f"{lo:g}-{hi:g} % interval from {self.samples} Monte Carlo samples (seed {self.seed}) "
                f"over {self.sources}")


def discharge_interval(section, samples=2000, seed=0, confidence=90.0, correlation=1.0):
    """The interval of ``section`` (a :class:`~.sections.SectionDischarge`)."""
    if not 0 < confidence < 100:
        raise RiverFlowError(f"CONFIDENCE is a percentage between 0 and 100 (e.g. 90 for 5-95 %), got {confidence}.")
    if not 0 <= correlation <= 1:
        raise RiverFlowError(f"STD_CORRELATION is between 0 (independent stations) and 1 (one common error), "
                             f"got {correlation}.")
    samples = int(samples)
    if samples < 10:
        raise RiverFlowError(f"MC_SAMPLES must be at least 10 (a few thousand for stable 5-95 % bounds), "
                             f"got {samples}.")
    rng = np.random.default_rng(seed)
    measured = ~section.filled
    vn = section.v_normal[measured]
    speed = np.hypot(section.u[measured], section.v[measured])
    std = section.speed_std[measured]
    has_std = np.isfinite(std)
    # Q(alpha, v) = alpha * c . v with c the depth x width weights through the fill matrix
    c = (section.panel_width * section.depth) @ section.fill_matrix
    a_lo, a_hi = section.alpha_range
    alphas = rng.uniform(a_lo, a_hi, samples)
    sources = [f"alpha uniform in {a_lo:.3g}-{a_hi:.3g}"]
    base = float(c @ vn)
    if np.any(has_std):
        std_n = np.where(has_std, std, 0.0) * np.divide(np.abs(vn), speed, out=np.ones_like(vn), where=speed > 0)
        common = rng.standard_normal(samples)
        own = rng.standard_normal((samples, len(vn)))
        e = np.sqrt(correlation) * common[:, None] + np.sqrt(1.0 - correlation) * own
        flux = base + (e * std_n[None, :]) @ c
        share = int(has_std.sum())
        sources.append(f"surface velocity +- speed_std at {share} of {len(vn)} measured stations "
                       f"(error correlation {correlation:g})")
    else:
        flux = np.full(samples, base)
        sources.append("alpha only: no speed_std at the stations (the velocity raster has no speed_std band, or "
                       "nodata there: one time window gives no spread), so velocity error is not included")
    q = alphas * flux
    lo, hi = (100.0 - confidence) / 2.0, 100.0 - (100.0 - confidence) / 2.0
    return DischargeInterval(low=float(np.percentile(q, lo)), high=float(np.percentile(q, hi)),
                             median=float(np.median(q)), std=float(q.std()), confidence=float(confidence),
                             samples=samples, seed=int(seed), sources="; ".join(sources))
