"""Test inputs made at test time from the real recordings (kinfilter.datasets), so that the
project holds no copy of them: spoiled stretches of frames that the fuzz run
(benchmarks/python/fuzz_filter.py) found, each written as the recipe of its faults, and the
Azure Kinect recording converted to the Body Tracking SDK's offline-processor JSON."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Dict, Tuple

import numpy as np

import kinfilter
from kinfilter import _core, datasets

AZURE_CSV = "azure_kinect/azure_positions.csv"
KERAAL_CTK = "keraal/G3-Kinect-CTK-P1T1-Unknown-C-0.txt"
ALL_JOINTS = None  # an ``untrusted`` entry for every joint of the frame


@dataclass(frozen=True)
class Spoil:
    """A stretch of a recording with a tracker's faults in it, as the fuzz run spoiled it.

    Frames ``first_frame`` on, ``frames`` of them; frame k is stamped ``first_t_s + k / 30`` s.
    The faults, by frame index within the stretch: ``moved`` joints teleported by (dx, dy, dz) m;
    ``values`` single coordinates (joint, axis) replaced by a non-finite or huge value; ``swapped``
    joints exchanged in pairs; ``untrusted`` joints given confidence 0; ``float32`` frames handed
    over in single precision (rounded through float32).
    """

    source: str
    first_frame: int
    frames: int
    first_t_s: float
    moved: Dict[Tuple[int, int], Tuple[float, float, float]] = field(default_factory=dict)
    values: Dict[Tuple[int, int, int], float] = field(default_factory=dict)
    swapped: Dict[int, Tuple[Tuple[int, int], ...]] = field(default_factory=dict)
    untrusted: Dict[int, object] = field(default_factory=dict)
    float32: Tuple[int, ...] = ()

    def make(self):
        """(positions (T, J, 3) m, confidence (T, J), timestamps (T,) s)."""
        recording = kinfilter.read(datasets.path(self.source))
        stretch = slice(self.first_frame, self.first_frame + self.frames)
        positions, confidence = recording.positions_m[stretch].copy(), recording.confidence[stretch].copy()
        for (k, joint), offset in self.moved.items():
            positions[k, joint] += offset
        for (k, joint, axis), value in self.values.items():
            positions[k, joint, axis] = value
        for k, pairs in self.swapped.items():
            for a, b in pairs:
                positions[k, [a, b]] = positions[k, [b, a]]
        for k, joints in self.untrusted.items():
            confidence[k, slice(None) if joints is ALL_JOINTS else list(joints)] = 0.0
        for k in self.float32:
            positions[k] = positions[k].astype(np.float32)
        return positions, confidence, self.first_t_s + np.arange(self.frames) / 30.0


_ARMS_SWAPPED = ((5, 12), (6, 13), (7, 14))  # Azure Kinect shoulder, elbow, wrist: left <-> right

# CTK (fuzz seed 12): the right hip (16) thrown 2.5 m at frame 8.
TORN_HIP = Spoil(
    KERAAL_CTK, 55, 11, 1 / 30.0,
    moved={(8, 16): (-1.986640889510145, -1.433272380285398, -0.15444105071053338)},
    untrusted={0: (2, 6, 24), 2: (12, 16), 3: (15,), 4: (7, 23), 5: (0,), 7: (4, 14), 8: (5,), 9: (3, 15, 20),
               10: (13,)},
    float32=(2, 4, 5, 9))

# Azure Kinect (fuzz seed 11): the pelvis (0) teleported at frame 3, the arms swapped twice.
LEGS_TORN = Spoil(
    AZURE_CSV, 911, 12, 3944.4524290383906,
    moved={(3, 0): (-0.6905721409925039, -0.7507474748109169, 0.32923582241515836)},
    swapped={2: _ARMS_SWAPPED, 4: _ARMS_SWAPPED},
    untrusted={1: (10, 12, 14), 4: (0, 1, 19, 20, 22), 5: (24, 30), 7: (25,), 8: (13, 28), 9: (10,), 10: (0, 21, 31)},
    float32=(0, 1, 4, 7, 8))

# Azure Kinect (fuzz seed 11): 108 frames whose stand-ins cross the knees, with these bone lengths.
LEGS_CROSSED = Spoil(
    AZURE_CSV, 29, 108, 0.3,
    moved={(99, 18): (0.6394202118848229, 1.7925663305463777, -1.6838080780366722)},
    values={(1, 2, 0): -np.inf, (7, 9, 2): np.inf, (14, 27, 2): np.nan, (26, 1, 2): np.inf, (37, 29, 1): -np.inf,
            (44, 3, 2): np.nan, (68, 24, 1): 1e12, (88, 15, 2): np.nan, (93, 7, 2): -np.inf, (102, 2, 2): np.nan,
            (107, 29, 1): -np.inf},
    swapped={k: _ARMS_SWAPPED for k in (26, 28, 32, 92, 95, 97)},
    untrusted={
        0: (14, 23, 24, 25), 2: (27,), 4: (12, 24), 5: (20,), 6: (25,), 7: (3, 25), 8: (31,), 9: (21, 24, 31),
        10: (6, 12), 12: (0,), 13: (2, 9, 19), 15: (1, 10, 24), 16: (22,), 18: (4, 23), 19: (1, 21), 20: (13,),
        21: (17, 26), 22: (20,), 23: (17,), 24: (6, 23, 26), 25: (26,), 26: (10,), 27: ALL_JOINTS, 28: (18, 26, 27),
        29: (7, 8, 10), 30: (13,), 31: (10,), 32: (7,), 33: (15, 23), 35: (1, 10), 36: (18, 23), 38: (2,),
        39: (17, 26), 41: (1, 3, 31), 42: (5,), 43: (5, 6, 11, 22), 45: (27, 31), 46: (11, 15, 17), 47: (3, 19),
        48: (13, 16), 49: (3, 20), 50: (29,), 51: (24,), 53: (17,), 54: (6, 10, 17), 55: (4, 8), 56: (5, 13),
        57: (0,), 58: (8, 18, 23, 30), 59: (12, 13, 25), 60: (31,), 61: (15,), 62: (11, 16), 65: (10, 27), 66: (31,),
        67: (4, 7, 24, 26), 68: (13,), 70: (25, 28), 71: (16,), 73: (16, 21), 74: (14, 17, 21, 27, 30), 76: (9, 23),
        77: (0, 4, 15, 27), 78: (7, 10, 28), 79: (29,), 80: (18,), 81: (27,), 83: (0, 2, 3, 19, 23), 84: ALL_JOINTS,
        85: (30,), 86: (5, 23, 28), 87: (19,), 88: (7, 10, 14), 89: (14, 17, 18), 91: (27, 30), 92: (2,),
        93: (9, 10, 27), 96: (7, 14, 19, 26, 28), 97: (23, 25), 98: (4, 27), 99: (9, 16), 100: (21, 27),
        101: (20, 28), 103: (5, 14, 23), 106: (15, 16, 28), 107: (23,)})
LEGS_CROSSED_BONE_LENGTHS_M = (0.30469171753412283, 0.24747276341976732, 0.3073360736924047, 0.24879306444696397,
                               0.4206812465880748, 0.4119729145203948, 0.4249713199137144, 0.41659977530145886)


# The offline processor's JSON ---------------------------------------------------------------
# The SDK's layout (joint_names, bone_list, frames of timestamp_usec and bodies), made from the
# CSV so that a file with two bodies exists: body 1 is the CSV's first 45 frames; body 2, its
# frames 315-344 moved 1000 mm along x, present from the 16th frame on. Timestamps start at 0.
# The CSV has no joint orientations and the offline processor writes no confidence levels.
TWO_BODIES_FRAMES = 45
SECOND_BODY = {"first_frame": 15, "source_frame": 315, "shift_mm": (1000.0, 0.0, 0.0)}


@lru_cache(maxsize=None)
def _azure_offline_processor_document() -> str:
    from kinfilter.formats.skeletons import HIERARCHIES

    recording = kinfilter.read(datasets.path(AZURE_CSV))
    names = list(_core.profile("azure_kinect").joint_names)
    positions_mm = np.round(recording.positions_m * 1000.0, 6)
    t_us = np.round((recording.timestamps_s - recording.timestamps_s[0]) * 1e6).astype(int)
    frames = []
    for k in range(TWO_BODIES_FRAMES):
        bodies = [{"body_id": 1, "joint_positions": positions_mm[k].tolist()}]
        if k >= SECOND_BODY["first_frame"]:
            moved = positions_mm[SECOND_BODY["source_frame"] + k - SECOND_BODY["first_frame"]] + SECOND_BODY["shift_mm"]
            bodies.append({"body_id": 2, "joint_positions": np.round(moved, 6).tolist()})
        frames.append({"bodies": bodies, "frame_id": k, "num_bodies": len(bodies), "timestamp_usec": int(t_us[k])})
    document = {"bone_list": [[parent, joint] for joint, parent in HIERARCHIES["azure_kinect"][1:]],
                "frames": frames, "joint_names": names, "k4abt_sdk_version": "1.1.2",
                "source_file": "converted from azure_positions.csv", "start_offset_usec": 0}
    return json.dumps(document, indent=4, sort_keys=True) + "\n"


def azure_offline_processor(folder: Path) -> Path:
    """Writes the two-body offline-processor JSON into ``folder`` and returns its path."""
    path = Path(folder) / "azure_offline_processor.json"
    path.write_text(_azure_offline_processor_document(), encoding="utf-8")
    return path
