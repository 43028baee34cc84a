"""KERAAL Kinect v2 text files (Nguyen, Devanne et al., IJCNN 2024).

One row a frame: 25 joints x (x, y, z, qx, qy, qz, qw), metres, camera frame, in the Kinect for
Windows SDK 2.0 JointType order. The files store neither timestamps nor tracking states: frames
are taken at the sensor's nominal 30 Hz and every joint as tracked.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kinfilter import _core
from kinfilter.formats.recording import Recording

KINECT_RATE_HZ = 30.0


def read_keraal_kinect(path: Path) -> Recording:
    """The file through the C++ core's reader (``kinfilter/keraal.hpp``), the one there is:
    ValueError ``'PATH': line N: ...`` for bad input."""
    profile = _core.profile("kinect_v2")
    joints = profile.joint_count
    rows = _core.read_keraal_kinect_table(str(path)).reshape(-1, joints, 7)
    frames = len(rows)
    return Recording(
        positions_m=np.ascontiguousarray(rows[:, :, :3]),
        confidence=np.ones((frames, joints)),
        timestamps_s=np.arange(frames) / KINECT_RATE_HZ,
        profile="kinect_v2",
        joint_names=tuple(profile.joint_names),
        orientations=np.ascontiguousarray(rows[:, :, 3:]),
    )
