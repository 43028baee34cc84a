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
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Optional

import numpy as np

from kinfilter import _core

HEIGHT_SOURCES = ("floor_plane", "estimated_floor", "segments", "default")
# Standing heights the filter accepts, metres; estimates are clipped to it.
HEIGHT_RANGE_M = (0.5, 2.8)

# A standing leg: hip-to-ankle distance at least this share of thigh + shank (equal bones: the
# knee flexed by under 2 acos(0.95) = 36 degrees) ...
_STANDING_STRAIGHTNESS = 0.95
# ... and the hip-to-ankle line within acos(0.9) = 26 degrees of the torso's up direction. Seated
# (KERAAL's exercises) or lying performers fail one of the two, and their head height says
# nothing about their stature.
_STANDING_ALIGNMENT = 0.9


@dataclasses.dataclass(frozen=True)
class HeightEstimate:
    """A standing height H in metres, where it came from (one of ``HEIGHT_SOURCES``; "default"
    is the configured ``height_m`` when nothing was observed), and how many frames it averages."""

    height_m: float
    source: str
    frames: int


@functools.lru_cache(maxsize=None)
def bone_ratios() -> np.ndarray:
    """(8,) Contini's ratio of each bone to H, in ``_core.bone_names()`` order (read-only)."""
    r = _core.contini_ratios()
    by_kind = {"upper_arm": r["upper_arm"], "forearm": r["forearm"], "thigh": r["thigh"], "shank": r["shank"]}
    ratios = np.array([by_kind[name.rsplit("_", 1)[0]] for name in _core.bone_names()], np.float64)
    ratios.flags.writeable = False
    return ratios


def contini_lengths(height_m: float) -> np.ndarray:
    """(8,) Contini's bone lengths in metres for a standing height in metres."""
    return np.array(_core.BodyModel.from_height(float(height_m)).bone_lengths_m, np.float64)


@functools.lru_cache(maxsize=None)
def eye_height_ratio() -> float:
    return float(_core.contini_ratios()["eye_height"])


@dataclasses.dataclass(frozen=True)
class RoleJoints:
    """A profile's joints in the roles the height estimate and the learner read, as indices
    (read once: each access to a bound profile's lists converts them anew)."""

    joint_count: int
    head: int
    neck: int
    pelvis: int
    legs: tuple  # (hip, knee, ankle) of each leg
    floor_points: np.ndarray  # joints that rest nearest the floor: ankles and their feet

    @classmethod
    def of(cls, profile) -> "RoleJoints":
        limbs = profile.limbs
        legs = tuple((limb.root, limb.middle, limb.end)
                     for name, limb in zip(_core.limb_names(), limbs) if name.startswith("leg"))
        ankles = [leg[2] for leg in legs]
        feet = [f.joint for f in profile.followers if f.anchor in ankles]
        return cls(profile.joint_count, profile.head, profile.neck, profile.pelvis, legs,
                   np.array(ankles + feet, np.intp))


def confident_joints(positions: np.ndarray, confidence: np.ndarray, threshold: float) -> tuple:
    """``(positions, confident)``: the positions with missing joints zeroed (so that no
    arithmetic on them warns or overflows), and (..., J) True where a joint is present and at
    least as confident as ``threshold``. A joint is missing, as in the core, when a coordinate
    is non-finite or beyond ``_core.max_coordinate_m``."""
    present = (np.abs(positions) <= _core.max_coordinate_m).all(axis=-1)  # False for NaN too
    return np.where(present[..., None], positions, 0.0), present & (confidence >= threshold)


def frame_heights(
    positions: np.ndarray,
    confident: np.ndarray,
    joints: RoleJoints,
    bone_lengths: np.ndarray,
    floor_plane: Optional[np.ndarray] = None,
) -> tuple:
    """Per-frame height estimates, NaN where a frame gives none: ``(from_floor (T,), from_segments
    (T,))``. ``from_floor`` uses ``floor_plane`` if given, else the estimated floor;
    ``from_segments`` the frame's ``_core.observed_bone_lengths``. (``np.add.reduce`` is ``np.sum``
    without its Python wrapper, which costs more than these small arrays' arithmetic.)"""
    head = positions[..., joints.head, :]
    head_seen = confident[..., joints.head]
    eye = eye_height_ratio()
    if floor_plane is not None:
        normal, offset = floor_plane[:3], floor_plane[3]
        size = np.sqrt(np.add.reduce(normal * normal))
        # Either orientation of the plane's normal gives the same height.
        above = np.abs((np.add.reduce(head * normal, axis=-1) + offset) / size)
        from_floor = np.where(head_seen, above / eye, np.nan)
    else:
        from_floor = _estimated_floor_heights(positions, confident, joints, head, head_seen, eye)
    per_bone = bone_lengths / bone_ratios()
    seen = np.isfinite(per_bone)
    count = seen.sum(axis=-1)
    # Summed bone by bone, so one frame and a batch of frames add in the same order.
    total = np.zeros(count.shape)
    for b in range(per_bone.shape[-1]):
        total = total + np.where(seen[..., b], per_bone[..., b], 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        from_segments = np.where(count > 0, total / count, np.nan)
    return from_floor, from_segments


def _estimated_floor_heights(positions, confident, joints: RoleJoints, head, head_seen, eye) -> np.ndarray:
    pelvis, neck = positions[..., joints.pelvis, :], positions[..., joints.neck, :]
    up = neck - pelvis
    up_size = np.sqrt(np.sum(up * up, axis=-1, keepdims=True))
    # A trunk of no length (neck on pelvis, or coordinates so small that their squares underflow)
    # has no axis: zero, not NaN, so the products below warn of nothing; torso_seen drops it.
    up = np.where(up_size > 0, up / np.where(up_size > 0, up_size, 1.0), 0.0)
    torso_seen = confident[..., joints.pelvis] & confident[..., joints.neck] & (up_size[..., 0] > 0)

    standing = np.zeros(head_seen.shape, bool)
    for leg_joints in joints.legs:
        hip, knee, ankle = (positions[..., j, :] for j in leg_joints)
        seen = confident[..., leg_joints[0]] & confident[..., leg_joints[1]] & confident[..., leg_joints[2]]
        leg = hip - ankle
        span = np.sqrt(np.add.reduce(leg * leg, axis=-1))
        thigh, shank = hip - knee, knee - ankle
        path = np.sqrt(np.add.reduce(thigh * thigh, axis=-1)) + np.sqrt(np.add.reduce(shank * shank, axis=-1))
        along = np.add.reduce(leg * up, axis=-1)
        standing |= seen & (span >= _STANDING_STRAIGHTNESS * path) & (along >= _STANDING_ALIGNMENT * span)

    points = joints.floor_points
    height_along_up = np.add.reduce(positions[..., points, :] * up[..., None, :], axis=-1)
    lowest = np.minimum.reduce(np.where(confident[..., points], height_along_up, np.inf), axis=-1)
    head_up = np.add.reduce(head * up, axis=-1)
    valid = head_seen & torso_seen & standing & np.isfinite(lowest)
    return np.where(valid, (head_up - lowest) / eye, np.nan)


def running_mean(values: np.ndarray, total: float = 0.0, count: int = 0) -> tuple:
    """Causal mean of the finite entries of ``values`` (T,), continuing a sum ``total`` of
    ``count`` earlier entries: ``(mean (T,), total (T,), count (T,))``, mean NaN while count is
    0. The sum adds one entry at a time in order, so any split of the entries gives the same
    numbers bit for bit."""
    finite = np.isfinite(values)
    totals = np.cumsum(np.concatenate(([total], np.where(finite, values, 0.0))))[1:]
    counts = count + np.cumsum(finite)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, totals / np.maximum(counts, 1), np.nan), totals, counts


def combine_heights(floor_mean, floor_count, segment_mean, segment_count, default_m: float) -> np.ndarray:
    """Height (T,): the floor's estimate where it has frames, else the segments', else the
    default."""
    return np.where(floor_count > 0, floor_mean, np.where(segment_count > 0, segment_mean, default_m))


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


