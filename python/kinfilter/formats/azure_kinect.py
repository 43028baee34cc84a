"""Azure Kinect Body Tracking output: the CSV PyMoCapViewer writes, and the JSON of the Body
Tracking SDK's offline processor.

CSV: ``;``-separated with a header row: ``timestamp`` (microseconds), ``body_idx``, then per k4abt
joint ``J (c);J (x);J (y);J (z)``: the confidence level (0 NONE, 1 LOW, 2 MEDIUM, 3 HIGH) and
millimetres in the depth camera's frame (y down). Levels become [0, 1] through the
``azure_kinect`` profile's ``confidence_levels``.

JSON (``k4abt_offline_processor``): ``joint_names`` (the k4abt joints), ``frames``, each with
``timestamp_usec`` and ``bodies``, each body with its ``body_id`` and ``joint_positions``
(millimetres, the same frame as the CSV) and ``joint_orientations`` (w, x, y, z). It stores no
confidence levels: every joint is read as tracked. A body's recording holds the frames it is in.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import List, Optional

import numpy as np

from kinfilter import _core
from kinfilter.formats.recording import Recording, file_error, load_json, numeric_rows, text_lines


def _csv_table(path: Path):
    """The header and the numeric rows of an Azure Kinect CSV."""
    names = list(_core.profile("azure_kinect").joint_names)
    rows = list(csv.reader(text_lines(path), delimiter=";"))
    header, table = (rows[0], rows[1:]) if rows else ([], [])
    if table and not table[-1]:
        table.pop()
    if not table:
        raise file_error(path, "expected a header row and at least one frame", line=len(rows) + 1)
    missing = [n for n in names if f"{n} (c)" not in header]
    if header[:2] != ["timestamp", "body_idx"] or missing:
        raise file_error(path, f"expected an Azure Kinect CSV header 'timestamp;body_idx;<JOINT> (c);...' with "
                         f"all {len(names)} k4abt joints, got {header[:3]}... missing {missing}", line=1)
    return header, numeric_rows(path, table, range(2, len(table) + 2), len(header), "Azure Kinect CSV")


def azure_kinect_csv_bodies(path: Path) -> List[int]:
    """The body ids (``body_idx``) an Azure Kinect CSV holds, ascending."""
    return np.unique(_csv_table(path)[1][:, 1]).astype(int).tolist()


def read_azure_kinect_csv(path: Path, body_id: Optional[int] = None) -> Recording:
    """Reads one body (the ``body_idx`` column); ``body_id`` is needed only when the file holds several."""
    profile = _core.profile("azure_kinect")
    names = list(profile.joint_names)
    header, values = _csv_table(path)
    body_id = _pick_body(path, np.unique(values[:, 1]).astype(int).tolist(), body_id)
    values = values[values[:, 1] == body_id]
    column = {name: i for i, name in enumerate(header)}
    levels = values[:, [column[f"{n} (c)"] for n in names]]
    level_map = np.asarray(profile.confidence_levels)
    if not np.all((levels == np.round(levels)) & (levels >= 0) & (levels < len(level_map))):
        frame = int(np.flatnonzero(~np.all((levels == np.round(levels)) & (levels >= 0) & (levels < len(level_map)),
                                           axis=1))[0])
        raise file_error(path, f"confidence levels must be integers in [0, {len(level_map) - 1}], got "
                         f"{np.unique(levels[frame]).tolist()}", frame=frame)
    xyz = np.stack([values[:, [column[f"{n} ({a})"] for n in names]] for a in "xyz"], axis=2)
    timestamps = values[:, 0] * 1e-6
    bad = np.flatnonzero(~(np.diff(timestamps) > 0))
    if len(bad):
        raise file_error(path, "timestamps must increase", frame=int(bad[0]) + 1)
    return Recording(
        positions_m=xyz / 1000.0,
        confidence=level_map[levels.astype(int)],
        timestamps_s=timestamps,
        profile="azure_kinect",
        joint_names=tuple(names),
    )


def _pick_body(path: Path, bodies: List[int], body_id: Optional[int]) -> int:
    if body_id is None:
        if len(bodies) != 1:
            raise file_error(path, f"holds bodies {bodies}; pass body_id= one of them")
        return bodies[0]
    if body_id not in bodies:
        raise file_error(path, f"body_id: expected one of the file's bodies {bodies}, got {body_id}")
    return body_id


def read_azure_kinect_json(path: Path, body_id: Optional[int] = None) -> Recording:
    """Reads one body of an offline-processor JSON; ``body_id`` is needed only when the file holds
    several (``azure_kinect_json_bodies`` lists them)."""
    profile = _core.profile("azure_kinect")
    names = list(profile.joint_names)
    document = load_json(path)
    if list(document.get("joint_names", [])) != names or not isinstance(document.get("frames"), list):
        raise file_error(path, f"expected the offline processor's JSON: joint_names (the {len(names)} k4abt "
                         "joints in order) and frames")
    picked = _pick_body(path, azure_kinect_json_bodies(path, document), body_id)
    timestamps, positions, orientations = [], [], []
    for k, frame in enumerate(document["frames"]):
        try:
            for body in frame["bodies"]:
                if body["body_id"] == picked:
                    xyz = np.array(body["joint_positions"], dtype=np.float64)
                    if xyz.shape != (len(names), 3):
                        raise ValueError(f"joint_positions of shape {xyz.shape}, expected ({len(names)}, 3)")
                    timestamps.append(float(frame["timestamp_usec"]) * 1e-6)
                    positions.append(xyz / 1000.0)
                    if "joint_orientations" in body:
                        wxyz = np.array(body["joint_orientations"], dtype=np.float64).reshape(len(names), 4)
                        orientations.append(wxyz[:, [1, 2, 3, 0]])
        except (KeyError, TypeError, ValueError) as error:
            raise file_error(path, f"expected timestamp_usec and bodies with body_id and joint_positions: {error}",
                             frame=k) from None
    t = np.array(timestamps)
    bad = np.flatnonzero(~np.isfinite(t) | np.r_[False, ~(np.diff(t) > 0)])
    if len(bad):
        raise file_error(path, "timestamp_usec must increase", frame=int(bad[0]))
    p = np.array(positions)
    return Recording(
        positions_m=np.where(np.isfinite(p), p, np.nan),
        confidence=np.isfinite(p).all(axis=2).astype(np.float64),
        timestamps_s=t,
        profile="azure_kinect",
        joint_names=tuple(names),
        orientations=np.array(orientations) if len(orientations) == len(positions) else None,
    )


def azure_kinect_json_bodies(path: Path, document: Optional[dict] = None) -> List[int]:
    """The body ids an offline-processor JSON holds, in order of first appearance."""
    document = load_json(path) if document is None else document
    seen: List[int] = []
    for k, frame in enumerate(document.get("frames", [])):
        try:
            ids = [int(body["body_id"]) for body in frame["bodies"]]
        except (KeyError, TypeError, ValueError):
            raise file_error(path, "expected bodies with a body_id", frame=k) from None
        seen += [i for i in ids if i not in seen]
    if not seen:
        raise file_error(path, "holds no body")
    return seen

