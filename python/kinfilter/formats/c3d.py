"""C3D motion-capture files through ezc3d (an optional dependency: ``pip install kinfilter[c3d]``).

Read: every point, in metres from the file's POINT:UNITS, NaN where the point's residual marks
it invalid, at POINT:RATE; points labelled as a profile's joints, or as a named mapping's source
joints (``skeletons.MAPPINGS``), come in that profile's layout. Written: one point a joint,
labelled with the profile's joint names, in millimetres (most C3D tools' unit), at the
trajectory's constant rate.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from kinfilter import _core
from kinfilter.formats.recording import Recording, constant_interval_s, file_error
from kinfilter.formats.skeletons import map_onto_profile

_UNITS_M = {"m": 1.0, "cm": 0.01, "mm": 0.001}


def _ezc3d():
    try:
        import ezc3d
    except ImportError:
        raise ImportError("C3D files need ezc3d: pip install 'kinfilter[c3d]' (or pip install ezc3d)") from None
    return ezc3d


def read_c3d(path: Path) -> Recording:
    ezc3d = _ezc3d()
    _check_size(path)
    try:
        c3d = ezc3d.c3d(str(path))
    except (OSError, RuntimeError, ValueError) as error:
        raise file_error(path, f"not a readable C3D file ({error})") from None
    point = c3d["parameters"]["POINT"]
    labels = [str(label).strip() for label in point["LABELS"]["value"]]
    units = [str(u).strip() for u in point["UNITS"]["value"]] if "UNITS" in point else []
    if not units or units[0] not in _UNITS_M:
        raise file_error(path, f"expected POINT:UNITS one of {sorted(_UNITS_M)}, got {units}")
    rate_hz = float(point["RATE"]["value"][0])
    points = c3d["data"]["points"]
    if not labels or points.shape[2] == 0 or not rate_hz > 0:
        raise file_error(path, f"expected labelled points over at least one frame at a positive rate, got "
                         f"{len(labels)} labels, {points.shape[2]} frames, {rate_hz} Hz")
    positions = points[:3].transpose(2, 1, 0) * _UNITS_M[units[0]]
    invalid = c3d["data"]["meta_points"]["residuals"][0].T < 0
    positions[invalid] = np.nan
    frames = positions.shape[0]
    return map_onto_profile(Recording(
        positions_m=np.ascontiguousarray(positions),
        confidence=np.where(np.isfinite(positions).all(axis=2), 1.0, 0.0),
        timestamps_s=np.arange(frames) / rate_hz,
        profile=None,
        joint_names=tuple(labels),
    ))


# The parameter section's processor type (its fourth byte, 83 + type): how the header's
# 16-bit words and its scale factor are stored.
_INTEL, _DEC, _MIPS = 84, 85, 86


def _check_size(path: Path) -> None:
    """Refuses a file that is not a C3D file, or is cut before the end of the frames its header
    declares, before ezc3d reads it: ezc3d reads a cut file as a shorter one, and spends half a
    minute on some cuts. The header (the first 512-byte block) gives the parameter section's
    block, the points and analog samples a frame, the first and last frame (16-bit: saturated
    past 65535 frames, where this is a lower bound), the data's first block and, by the scale
    factor's sign, 4-byte floats or 2-byte integers."""
    with open(path, "rb") as stream:
        header = stream.read(512)
        if len(header) == 512 and header[1] == 0x50 and header[0] >= 2:
            stream.seek((header[0] - 1) * 512)
            parameters = stream.read(4)
        else:
            parameters = b""
        size = stream.seek(0, 2)
    if len(parameters) < 4 or parameters[3] not in (_INTEL, _DEC, _MIPS):
        raise file_error(path, "not a C3D file (no header block with its 0x50 key and a parameter section)")
    processor = parameters[3]
    points, analog, first_frame, last_frame = struct.unpack(
        ">HHHH" if processor == _MIPS else "<HHHH", header[2:10])
    (data_start,) = struct.unpack(">H" if processor == _MIPS else "<H", header[16:18])
    # The scale factor's sign bit: the top bit of its last byte (Intel), of its first (MIPS),
    # or of its second (DEC, two little-endian 16-bit words with the sign in the first).
    floats = bool(header[12 + {_INTEL: 3, _MIPS: 0, _DEC: 1}[processor]] & 0x80)
    frames = last_frame - first_frame + 1
    needed = (data_start - 1) * 512 + max(frames, 0) * (4 * points + analog) * (4 if floats else 2)
    if data_start < 1 or size < needed:
        raise file_error(path, f"truncated: its header declares {frames} frames of {points} points from "
                         f"block {data_start}, {needed} bytes, and the file has {size}")


def write_c3d(path: Path, trajectory, profile_name: str) -> None:
    ezc3d = _ezc3d()
    names = list(_core.profile(profile_name).joint_names)
    interval = constant_interval_s(trajectory.timestamps_s, "C3D")
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [1.0 / interval]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(names)
    c3d["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    points = np.ones((4, len(names), len(trajectory.timestamps_s)))
    points[:3] = trajectory.positions_m.transpose(2, 1, 0) * 1000.0
    c3d["data"]["points"] = points
    c3d.write(str(path))
