"""The whole-body flip's case in the ablation (SIMULATED): a body tracker that turns the
performer's front and back (the Azure Kinect's with glasses on, OpenPose's) reports every left
joint as the right one for a stretch of frames. The clean motion, with its left and right labels
exchanged on the whole body over evenly spaced one-second stretches and nothing else spoiled,
goes through the defaults and through the defaults without the whole-body test of the swap
repair (``trust_flip_margin_share = 1``, which never relabels the whole body), and each is
scored over the flipped frames: is the left wrist on the performer's left, and how far are the
arm joints from the clean motion.
"""

from __future__ import annotations

import dataclasses
from typing import Dict, Tuple

import numpy as np

from kinfilter import _core
from kinfilter.evaluation.metrics import ARM_JOINTS, FlipCase
from kinfilter.filter import Filter
from kinfilter.formats import Recording

SPANS = 4
SPAN_S = 1.0
# The defaults, and the defaults with the whole-body test off (the limb pairs' stays).
STREAMS: Dict[str, dict] = {"adaptive_lengths": {}, "without_whole_body_flip_test": {"trust_flip_margin_share": 1.0}}


def exchanged(values: np.ndarray, profile: str, frames) -> np.ndarray:
    """``values`` (T, J, ...) of a ``profile`` layout with every joint's labelled left and its
    namesake's labelled right exchanged in ``frames`` (a mask or a slice of T), the face's
    included: what a tracker that took the front for the back reports. The pairs are the swap
    repair's own (``_core.mirror_groups``)."""
    groups = _core.mirror_groups(_core.profile(profile))
    # One permutation: the body's pairs, and the face's where the body leaves a joint alone.
    mirror = [b if b != j else f for j, (b, f) in enumerate(zip(groups.body, groups.face))]
    rows = np.arange(len(values))[frames]
    out = values.copy()
    out[rows] = values[rows][:, mirror]
    return out


def flipped(clean: Recording, spans: int = SPANS, span_s: float = SPAN_S) -> Tuple[Recording, np.ndarray]:
    """``clean`` with its labels exchanged (``exchanged``) over ``spans`` stretches of ``span_s``
    seconds spread evenly over the motion; and the (T,) flipped frames."""
    frames = len(clean.timestamps_s)
    length = max(1, int(round(span_s / float(np.median(np.diff(clean.timestamps_s))))))
    mask = np.zeros(frames, bool)
    for k in range(1, spans + 1):
        start = k * frames // (spans + 1) - length // 2
        mask[max(start, 1):start + length] = True  # never the first frame: a stream starts on true labels
    return dataclasses.replace(clean, positions_m=exchanged(clean.positions_m, clean.profile, mask),
                               confidence=exchanged(clean.confidence, clean.profile, mask)), mask


def run(clean: Recording, source: str) -> FlipCase:
    """The case on ``clean`` (Kinect v2 layout): per stream (raw, ``STREAMS``), the share of the
    flipped frames whose left wrist is on the performer's left of the clean motion's midline, and
    the arm joints' mean distance from the clean motion over those frames."""
    tracked, mask = flipped(clean)
    names = list(clean.joint_names)
    at = {n: names.index(n) for n in ("ShoulderLeft", "ShoulderRight", "WristLeft")}
    arm = [names.index(j) for j in ARM_JOINTS]
    truth = clean.positions_m[mask]
    # The performer's right, and her midline, from the clean motion's shoulders.
    right = truth[:, at["ShoulderRight"]] - truth[:, at["ShoulderLeft"]]
    middle = 0.5 * (truth[:, at["ShoulderRight"]] + truth[:, at["ShoulderLeft"]])
    outputs = {"raw": (tracked.positions_m, None)}
    for name, overrides in STREAMS.items():
        out = Filter(clean.profile, overrides).filter_sequence(tracked.positions_m, tracked.confidence,
                                                                tracked.timestamps_s)
        outputs[name] = (out.positions_m, out.flags)
    on_left, error, repaired = {}, {}, {}
    for name, (positions, flags) in outputs.items():
        wrist = positions[mask, at["WristLeft"]]
        on_left[name] = float(100.0 * np.mean(np.sum((wrist - middle) * right, axis=1) < 0.0))
        error[name] = float(100.0 * np.nanmean(np.linalg.norm(positions[mask][:, arm] - truth[:, arm], axis=-1)))
        if flags is not None:
            repaired[name] = int(np.count_nonzero(flags & int(_core.JointFlag.swap_repaired)))
    return FlipCase(source, SPANS, int(mask.sum()), on_left, error, repaired)
