"""KERAAL Vicon/ART rigid-body target files (Nguyen, Devanne et al., IJCNN 2024).

One row a frame: 17 ART targets x (x, y, z, qx, qy, qz, qw), millimetres, lab frame (z up). The
quaternion turns target coordinates into lab coordinates (p_lab = R(q) p_target + x): with it
the SCoRE fit (``kinfilter.evaluation.score``) leaves a few millimetres of residual, with its
conjugate tens of centimetres. Two rows per Kinect frame: 60 Hz, no timestamps stored.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kinfilter.formats.recording import Recording, rows_of_numbers

TARGET_NAMES = (
    "RightForearm", "LeftForearm", "RightArm", "LeftArm", "Chest", "RightThigh", "LeftThigh",
    "RightShoulder", "LeftShoulder", "RightHand", "LeftHand", "RightFoot", "LeftFoot", "Hips",
    "Head", "RightTibia", "LeftTibia",
)
VICON_RATE_HZ = 60.0


def read_keraal_vicon(path: Path) -> Recording:
    targets = len(TARGET_NAMES)
    rows = rows_of_numbers(Path(path), targets * 7, "KERAAL Vicon/ART").reshape(-1, targets, 7)
    frames = len(rows)
    quaternions = rows[:, :, 3:]
    norms = np.linalg.norm(quaternions, axis=2, keepdims=True)
    # A target the system lost is written as zeros; it is missing, not at the lab origin.
    lost = (norms[..., 0] < 0.5) | ~np.isfinite(rows).all(axis=2)
    positions = rows[:, :, :3] / 1000.0
    positions[lost] = np.nan
    quaternions = np.where(lost[..., None], np.nan, quaternions / np.where(norms > 0, norms, 1.0))
    return Recording(
        positions_m=np.ascontiguousarray(positions),
        confidence=(~lost).astype(np.float64),
        timestamps_s=np.arange(frames) / VICON_RATE_HZ,
        profile=None,
        joint_names=TARGET_NAMES,
        orientations=np.ascontiguousarray(quaternions),
    )
