"""Joint centres from two segments' 6-DoF poses: SCoRE (Ehrig et al., J. Biomech. 2006).

A joint centre is the point fixed in both adjacent segments: c_a in segment a's frame and c_b in
segment b's, with R_a(t) c_a + x_a(t) = R_b(t) c_b + x_b(t) for every frame t. Stacked over the
frames this is the linear least-squares problem [R_a(t), -R_b(t)] [c_a; c_b] = x_b(t) - x_a(t).
The centre at frame t is the mean of the two segments' estimates of it, and the residual (the
distance between those two estimates) says how well the segments turned about one point.
"""

from __future__ import annotations

import dataclasses
from typing import Dict, Tuple

import numpy as np

from kinfilter.formats import Recording

# Kinect v2 joint <- (proximal target, distal target) of the KERAAL ART set.
JOINT_TARGETS: Dict[str, Tuple[str, str]] = {
    "ShoulderRight": ("RightShoulder", "RightArm"),
    "ElbowRight": ("RightArm", "RightForearm"),
    "WristRight": ("RightForearm", "RightHand"),
    "ShoulderLeft": ("LeftShoulder", "LeftArm"),
    "ElbowLeft": ("LeftArm", "LeftForearm"),
    "WristLeft": ("LeftForearm", "LeftHand"),
    "HipRight": ("Hips", "RightThigh"),
    "KneeRight": ("RightThigh", "RightTibia"),
    "HipLeft": ("Hips", "LeftThigh"),
    "KneeLeft": ("LeftThigh", "LeftTibia"),
}

# A centre whose RMS residual exceeds this did not come out of a rotation about one point: too
# little relative motion, a target slipping on the skin, or a joint that is no ball joint. Well
# fitted centres on KERAAL leave 1-10 mm; 20 mm is twice the worst of those.
MAX_RESIDUAL_M = 0.020
# Directions whose singular value is below this fraction of the largest are left at the
# minimum-norm solution: a hinge (the knee) fixes its axis, not the point along it.
_RELATIVE_SINGULAR_CUTOFF = 1e-3


def rotation_matrices(quaternions_xyzw: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices of (..., 4) unit quaternions stored (x, y, z, w)."""
    x, y, z, w = np.moveaxis(np.asarray(quaternions_xyzw, dtype=np.float64), -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


@dataclasses.dataclass(frozen=True)
class JointCentre:
    """positions_m (T, 3) m (NaN where a segment is missing); local_a_m, local_b_m the centre in
    each segment's frame; residual_m the RMS distance between the segments' estimates."""

    positions_m: np.ndarray
    local_a_m: np.ndarray
    local_b_m: np.ndarray
    residual_m: float


def fit_joint_centre(rotations_a, positions_a, rotations_b, positions_b) -> JointCentre:
    """SCoRE over the frames where both segments are present: rotations (T, 3, 3), positions
    (T, 3) metres of each segment's frame in a common world frame."""
    ra, xa = np.asarray(rotations_a, float), np.asarray(positions_a, float)
    rb, xb = np.asarray(rotations_b, float), np.asarray(positions_b, float)
    frames = len(xa)
    for name, value, shape in (("rotations_a", ra, (frames, 3, 3)), ("rotations_b", rb, (frames, 3, 3)),
                               ("positions_b", xb, (frames, 3))):
        if value.shape != shape:
            raise ValueError(f"{name}: expected shape {shape}, got {value.shape}")
    valid = np.isfinite(ra).all(axis=(1, 2)) & np.isfinite(rb).all(axis=(1, 2))
    valid &= np.isfinite(xa).all(axis=1) & np.isfinite(xb).all(axis=1)
    if np.count_nonzero(valid) < 3:
        raise ValueError(f"positions_a: SCoRE needs at least 3 frames with both segments, got {np.count_nonzero(valid)}")
    system = np.concatenate([ra[valid], -rb[valid]], axis=2).reshape(-1, 6)
    rhs = (xb[valid] - xa[valid]).reshape(-1)
    solution, *_ = np.linalg.lstsq(system, rhs, rcond=_RELATIVE_SINGULAR_CUTOFF)
    local_a, local_b = solution[:3], solution[3:]
    from_a = np.einsum("tij,j->ti", ra, local_a) + xa
    from_b = np.einsum("tij,j->ti", rb, local_b) + xb
    gap = np.linalg.norm(from_a - from_b, axis=1)[valid]
    centre = 0.5 * (from_a + from_b)
    centre[~valid] = np.nan
    return JointCentre(centre, local_a, local_b, float(np.sqrt(np.mean(gap ** 2))))


@dataclasses.dataclass(frozen=True)
class GroundTruth:
    """Joint centres by Kinect v2 joint name: positions (T, 3) m in the reference's frame;
    residuals_m for every fitted centre, accepted or not; rejected: the names left out."""

    joints: Dict[str, np.ndarray]
    residuals_m: Dict[str, float]
    rejected: Tuple[str, ...]
    timestamps_s: np.ndarray


def ground_truth(targets: Recording, max_residual_m: float = MAX_RESIDUAL_M) -> GroundTruth:
    """SCoRE joint centres from a KERAAL ART target recording (``orientations`` required)."""
    if targets.orientations is None:
        raise ValueError("targets: expected a recording with orientations (a KERAAL Vicon/ART file)")
    rotations = rotation_matrices(targets.orientations)
    index = {name: i for i, name in enumerate(targets.joint_names)}
    joints, residuals, rejected = {}, {}, []
    for joint, (a, b) in JOINT_TARGETS.items():
        if a not in index or b not in index:
            raise KeyError(f"targets: expected targets {a!r} and {b!r}; known: {list(targets.joint_names)}")
        fit = fit_joint_centre(rotations[:, index[a]], targets.positions_m[:, index[a]],
                               rotations[:, index[b]], targets.positions_m[:, index[b]])
        residuals[joint] = fit.residual_m
        if fit.residual_m <= max_residual_m:
            joints[joint] = fit.positions_m
        else:
            rejected.append(joint)
    return GroundTruth(joints, residuals, tuple(rejected), targets.timestamps_s)
