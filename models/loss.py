"""Training loss and flow metrics on valid pixels (paper section 2.7, RAFT section 3.4).

All functions take flows (B, 2, H, W) in px per step and a valid mask
(B, H, W) (1 = water inside the reference and the footprint); invalid pixels
never count.
"""

import math

import torch

#: FL outlier thresholds (section 3.1: "absolute (3 px) and relative (5%)")
FL_ABSOLUTE_PX = 3.0
FL_RELATIVE = 0.05


def masked_l1(prediction, target, valid):
    """Mean |prediction - target| over valid pixels and both components (0 when nothing is valid).

    Normalised by the count of valid pixels, not by all pixels as RAFT's code
    does: a patch that is 30 % water then weighs as much as one of open water.
    """
    valid = valid.to(prediction.dtype).unsqueeze(1)
    count = valid.sum() * 2
    return (valid * (prediction - target).abs()).sum() / count.clamp(min=1.0)


def sequence_loss(predictions, target, valid, gamma=0.8):
    """RAFT's sequence loss: sum_i gamma^(n-1-i) * masked L1 of iteration i (the last weighs 1)."""
    n = len(predictions)
    if n == 0:
        raise ValueError("sequence_loss needs at least one prediction")
    total = 0.0
    for i, prediction in enumerate(predictions):
        total = total + gamma ** (n - 1 - i) * masked_l1(prediction, target, valid)
    return total


def flow_error_sums(prediction, target, valid):
    """Sums over valid pixels for epoch metrics: dict(count, epe, aae_deg, outliers) as Python floats.

    EPE (Eq. 9) in px; AAE (Eq. 11, with the +1 terms) in degrees; outliers
    (FL): EPE > 3 px and EPE > 5 % of |target|. Divide by ``count`` to get
    means (see :func:`flow_metrics`); sums let batches and ranks be combined.
    """
    with torch.no_grad():
        mask = valid.bool()
        up, vp = prediction[:, 0][mask].double(), prediction[:, 1][mask].double()
        ur, vr = target[:, 0][mask].double(), target[:, 1][mask].double()
        epe = torch.sqrt((up - ur) ** 2 + (vp - vr) ** 2)
        cosine = (up * ur + vp * vr + 1.0) / torch.sqrt((up ** 2 + vp ** 2 + 1.0) * (ur ** 2 + vr ** 2 + 1.0))
        aae = torch.rad2deg(torch.arccos(cosine.clamp(-1.0, 1.0)))
        magnitude = torch.sqrt(ur ** 2 + vr ** 2)
        outliers = (epe > FL_ABSOLUTE_PX) & (epe > FL_RELATIVE * magnitude)
        return {"count": float(mask.sum()), "epe": float(epe.sum()), "aae_deg": float(aae.sum()),
                "outliers": float(outliers.sum())}


def flow_metrics(sums):
    """Means from (accumulated) :func:`flow_error_sums`: dict(epe px, aae deg, fl percent); NaN when empty."""
    count = sums["count"]
    if count <= 0:
        return {"epe": math.nan, "aae": math.nan, "fl": math.nan}
    return {"epe": sums["epe"] / count, "aae": sums["aae_deg"] / count, "fl": 100.0 * sums["outliers"] / count}


def add_sums(total, sums):
    for key, value in sums.items():
        total[key] = total.get(key, 0.0) + value
    return total
