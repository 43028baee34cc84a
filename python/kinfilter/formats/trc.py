"""TRC marker files (OpenSim's text format, which its IK tool and Pose2Sim read): a five-line
header (file type; rate and units; marker names; X1 Y1 Z1 ... labels), then one tab-separated row
a frame, ``Frame#``, ``Time`` (s) and each marker's x, y, z. Written in millimetres, one marker a
joint; read in metres from the header's Units."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kinfilter import _core
from kinfilter.formats.recording import Recording, constant_interval_s, file_error, final_name, rows_of_numbers, text_lines
from kinfilter.formats.skeletons import map_onto_profile

_UNITS_M = {"m": 1.0, "cm": 0.01, "mm": 0.001}
_HEADER_LINES = 5


def write_trc(path: Path, trajectory, profile_name: str) -> None:
    names = list(_core.profile(profile_name).joint_names)
    frames = len(trajectory.timestamps_s)
    rate_hz = 1.0 / constant_interval_s(trajectory.timestamps_s, "TRC")
    table = np.concatenate([np.arange(1, frames + 1)[:, None], trajectory.timestamps_s[:, None],
                            trajectory.positions_m.reshape(frames, -1) * 1000.0], axis=1)
    with open(path, "w", encoding="utf-8", newline="") as out:
        out.write(f"PathFileType\t4\t(X/Y/Z)\t{final_name(path)}\n")
        out.write("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n")
        out.write(f"{rate_hz:.6f}\t{rate_hz:.6f}\t{frames}\t{len(names)}\tmm\t{rate_hz:.6f}\t1\t{frames}\n")
        out.write("Frame#\tTime\t" + "".join(f"{n}\t\t\t" for n in names).rstrip("\t") + "\n")
        out.write("\t\t" + "\t".join(f"X{i}\tY{i}\tZ{i}" for i in range(1, len(names) + 1)) + "\n")
        out.write("\n")
        np.savetxt(out, table, fmt=["%d", "%.6f"] + ["%.5f"] * (3 * len(names)), delimiter="\t")


def read_trc(path: Path) -> Recording:
    lines = text_lines(path)
    if len(lines) < _HEADER_LINES or not lines[0].startswith("PathFileType"):
        raise file_error(path, "expected a TRC header (PathFileType, rates, marker names, X1 Y1 Z1 ...)",
                         line=min(len(lines), 1) or 1)
    keys, values = lines[1].split("\t"), lines[2].split("\t")
    settings = dict(zip(keys, values))
    try:
        rate_hz = float(settings["DataRate"])
        unit_m = _UNITS_M[settings["Units"].strip()]
        markers = int(settings["NumMarkers"])
    except (KeyError, ValueError):
        raise file_error(path, f"expected DataRate, NumMarkers and Units (one of {sorted(_UNITS_M)})", line=3) from None
    names = [n.strip() for n in lines[3].split("\t")[2:] if n.strip()]
    if len(names) != markers:
        raise file_error(path, f"the header declares {markers} markers and names {len(names)}", line=4)
    table = rows_of_numbers(path, 2 + 3 * markers, "TRC", delimiter="\t", header_lines=_HEADER_LINES)
    frames = len(table)
    timestamps = table[:, 1]
    bad = np.flatnonzero(~np.isfinite(timestamps) | np.r_[False, ~(np.diff(timestamps) > 0)])
    if len(bad) or not rate_hz > 0:
        raise file_error(path, "times must be finite and increase, at a positive DataRate",
                         frame=int(bad[0]) if len(bad) else None)
    positions = table[:, 2:].reshape(frames, markers, 3) * unit_m
    return map_onto_profile(Recording(
        positions_m=np.ascontiguousarray(positions),
        confidence=np.where(np.isfinite(positions).all(axis=2), 1.0, 0.0),
        timestamps_s=np.ascontiguousarray(timestamps),
        profile=None,
        joint_names=tuple(names),
    ))
