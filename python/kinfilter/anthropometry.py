"""The performer's height and Contini's segment lengths (Sec. 4, "Initialization").

Contini's ratios (Drillis & Contini 1966) are read from the C++ core, their one home. The height
H follows the paper: H = He / eye_height, He the head centroid's height over the floor. The floor
is, in this order of preference:

1. ``floor_plane``: a plane given by the user or reported by the tracker (Kinect v2 and Azure
   Kinect report one), ``(a, b, c, d)`` with ``a x + b y + c z + d = 0`` in the input's frame;
2. ``estimated_floor``: in a frame where the performer stands (a leg straight and along the
   torso), the plane perpendicular to the torso's up direction through the lowest confident foot
   or ankle point;
3. ``segments``: no floor, so H comes from the observed bones through the same ratios.

Per-frame estimates are averaged over the initialisation phase, the first ``learn_frames`` frames
of the stream, as the paper averages the face centroid's height while the performer stands still.
The core measures them and keeps their sums (``_core.add_height_estimates``, ``_core.HeightSums``):
a stream's learner does so in each of its first frames.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Optional

import numpy as np

from kinfilter import _core

HEIGHT_SOURCES = ("floor_plane", "estimated_floor", "segments", "default")
# Standing heights the filter accepts, metres; estimates are clipped to it.
HEIGHT_RANGE_M = tuple(_core.height_range_m)


@dataclasses.dataclass(frozen=True)
class HeightEstimate:
    """A standing height H in metres, where it came from (one of ``HEIGHT_SOURCES``; "default"
    is the configured ``height_m`` when nothing was observed), and how many frames it averages."""

    height_m: float
    source: str
    frames: int


@functools.lru_cache(maxsize=None)
def bone_ratios() -> np.ndarray:
    """(8,) Contini's ratio of each bone to H, in ``_core.bone_names()`` order (read-only): the
    core's bone lengths for a height of one metre."""
    ratios = contini_lengths(1.0)
    ratios.flags.writeable = False
    return ratios


def contini_lengths(height_m: float) -> np.ndarray:
    """(8,) Contini's bone lengths in metres for a standing height in metres."""
    return np.array(_core.BodyModel.from_height(float(height_m)).bone_lengths_m, np.float64)


def as_floor_plane(floor_plane) -> Optional[np.ndarray]:
    """A validated (4,) floor plane, or None."""
    if floor_plane is None:
        return None
    try:
        plane = np.asarray(floor_plane, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int beyond any float
        plane = np.full(0, np.nan)
    if plane.shape == (4,) and np.isfinite(plane).all() and np.any(plane[:3]):
        # The same plane with the normal's largest component 1, so that the normal's length
        # neither overflows (1e154) nor underflows (5e-324) when the heights divide by it; a d
        # that overflows then (1 with a normal of 5e-324) is a plane beyond reach, refused below.
        with np.errstate(over="ignore"):
            plane = plane / np.abs(plane[:3]).max()
    if plane.shape != (4,) or not np.isfinite(plane).all() or not np.any(plane[:3]):
        raise ValueError(
            f"floor_plane: expected 4 finite numbers (a, b, c, d) of a x + b y + c z + d = 0 with "
            f"(a, b, c) not zero and d / max(|a|, |b|, |c|) finite, got {floor_plane!r}"
        )
    return plane


