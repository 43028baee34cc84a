"""kinfilter's own output: CSV, NPZ and JSON of a filtered trajectory, and their readers.

All three hold the same things: the timestamps (s), every joint's position (m), its flag bits
(``kinfilter.JointFlag``) and the model's joint angles (rad); NPZ and JSON add the profile and
the bone lengths (m) the learner reached at each input frame. Read back, they are recordings of
the filtered poses (confidence 1: every filtered joint is valid).

CSV: one row a frame, a header row of named columns with their units: ``t_s``, then
``<joint>_x_m, <joint>_y_m, <joint>_z_m`` per joint, ``<joint>_flags`` per joint, and
``<angle>_rad`` per joint angle.
"""

from __future__ import annotations

import json
import zipfile
import zlib
from pathlib import Path
from typing import List

import numpy as np

from kinfilter import _core
from kinfilter.formats.recording import Recording, file_error, load_json, rows_of_numbers, text_lines
from kinfilter.formats.skeletons import map_onto_profile

JSON_FORMAT_TAG = "kinfilter trajectory"
CSV_TIME_COLUMN = "t_s"


def csv_header(joint_names) -> List[str]:
    angles = [f"{a}_rad" for a in _core.joint_angle_names()]
    xyz = [f"{j}_{axis}_m" for j in joint_names for axis in "xyz"]
    return [CSV_TIME_COLUMN] + xyz + [f"{j}_flags" for j in joint_names] + angles


def write_csv(path: Path, trajectory, profile_name: str) -> None:
    names = _core.profile(profile_name).joint_names
    frames = len(trajectory.timestamps_s)
    table = np.concatenate([trajectory.timestamps_s[:, None], trajectory.positions_m.reshape(frames, -1),
                            trajectory.flags.astype(np.float64), trajectory.joint_angles_rad], axis=1)
    flag_columns = slice(1 + 3 * len(names), 1 + 4 * len(names))
    formats = ["%.6f"] * table.shape[1]
    formats[flag_columns] = ["%d"] * len(names)
    with open(path, "w", encoding="utf-8", newline="") as out:
        out.write(",".join(csv_header(names)) + "\n")
        np.savetxt(out, table, fmt=formats, delimiter=",")


def read_csv(path: Path) -> Recording:
    lines = text_lines(path)
    header = lines[0].split(",") if lines else []
    joints = [c[:-4] for c in header if c.endswith("_x_m")]
    if not header or header[0] != CSV_TIME_COLUMN or header != csv_header(joints):
        raise file_error(path, f"expected kinfilter's CSV header '{CSV_TIME_COLUMN},<joint>_x_m,...', "
                         f"got {lines[0][:60]!r}" if lines else "expected kinfilter's CSV header, got an empty file",
                         line=1)
    table = rows_of_numbers(path, len(header), "kinfilter CSV", delimiter=",", header_lines=1)
    frames = len(table)
    return _recording(path, table[:, 0], table[:, 1:1 + 3 * len(joints)].reshape(frames, len(joints), 3), joints)


def write_npz(path: Path, trajectory, profile_name: str) -> None:
    arrays = dict(timestamps=trajectory.timestamps_s, positions=trajectory.positions_m, flags=trajectory.flags,
                  joint_angles=trajectory.joint_angles_rad, profile=np.array(profile_name),
                  joint_names=np.array(_core.profile(profile_name).joint_names),
                  joint_angle_names=np.array(_core.joint_angle_names()), bone_names=np.array(_core.bone_names()))
    if trajectory.bone_lengths_m is not None:  # flush's trajectory has none
        arrays["bone_lengths"] = trajectory.bone_lengths_m
    with open(path, "wb") as out:
        np.savez_compressed(out, **arrays)


def read_npz(path: Path) -> Recording:
    try:  # np.load given an open file: given a path, it leaks the file on a broken archive
        with open(path, "rb") as stream, np.load(stream, allow_pickle=False) as data:
            timestamps, positions, names = data["timestamps"], data["positions"], data["joint_names"].tolist()
    except (zipfile.BadZipFile, zlib.error, NotImplementedError, KeyError, ValueError, EOFError, OSError) as error:
        raise file_error(path, f"expected kinfilter's NPZ (timestamps, positions, joint_names), got: {error}") from None
    if positions.ndim != 3 or positions.shape[1:] != (len(names), 3) or timestamps.shape != positions.shape[:1]:
        raise file_error(path, f"expected positions (T, {len(names)}, 3) and timestamps (T,), got "
                         f"{positions.shape} and {timestamps.shape}")
    return _recording(path, timestamps, positions, names)


def write_json(path: Path, trajectory, profile_name: str) -> None:
    names = list(_core.profile(profile_name).joint_names)
    document = {
        "format": JSON_FORMAT_TAG,
        "profile": profile_name,
        "joint_names": names,
        "joint_angle_names": list(_core.joint_angle_names()),
        "bone_names": list(_core.bone_names()),
        "timestamps_s": np.round(trajectory.timestamps_s, 9).tolist(),
        "positions_m": np.round(trajectory.positions_m, 7).tolist(),
        "flags": trajectory.flags.tolist(),
        "joint_angles_rad": np.round(trajectory.joint_angles_rad, 7).tolist(),
        "bone_lengths_m": None if trajectory.bone_lengths_m is None else np.round(trajectory.bone_lengths_m, 7).tolist(),
    }
    with open(path, "w", encoding="utf-8") as out:
        json.dump(document, out, separators=(",", ":"))


def read_json(path: Path) -> Recording:
    document = load_json(path)
    try:
        names = list(document["joint_names"])
        timestamps = np.array(document["timestamps_s"], dtype=np.float64)
        positions = np.array(document["positions_m"], dtype=np.float64)
    except (KeyError, TypeError, ValueError) as error:
        raise file_error(path, f"expected kinfilter's JSON (joint_names, timestamps_s, positions_m), got: {error}") from None
    if positions.ndim != 3 or positions.shape[1:] != (len(names), 3) or timestamps.shape != positions.shape[:1]:
        bad = next((t for t, frame in enumerate(document["positions_m"])
                    if np.shape(frame) != (len(names), 3)), None)
        raise file_error(path, f"expected {len(names)} joints of 3 coordinates a frame and one timestamp each",
                         frame=bad)
    return _recording(path, timestamps, positions, names)


def _recording(path: Path, timestamps: np.ndarray, positions: np.ndarray, names) -> Recording:
    if len(timestamps) == 0:
        raise file_error(path, "expected at least one frame, got none")
    bad = np.flatnonzero(~np.isfinite(timestamps) | np.r_[False, ~(np.diff(timestamps) > 0)])
    if len(bad):
        raise file_error(path, "timestamps must be finite and increase", frame=int(bad[0]))
    return map_onto_profile(Recording(
        positions_m=np.ascontiguousarray(positions, dtype=np.float64),
        confidence=np.where(np.isfinite(positions).all(axis=2), 1.0, 0.0),
        timestamps_s=np.asarray(timestamps, dtype=np.float64),
        profile=None,
        joint_names=tuple(str(n) for n in names),
    ))
