"""UI-PRMD files (Vakanski, Jun, Paul, Baker, Data 2018, 3(1):2; PDDL 1.0): a Kinect v2 and a
Vicon system recorded at once.

Kinect (``Kinect/Positions/mXX_sYY_eZZ_positions.txt[.gz]``): one comma-separated row a frame,
22 joints x (x, y, z) centimetres, stored as a BVH file stores a skeleton: joint 0 absolute,
every other joint its offset from its parent in the parent's frame. The matching
``Kinect/Angles/mXX_sYY_eZZ_angles.txt[.gz]`` holds each joint's local Euler angles (x, y, z
columns, degrees). The reader rebuilds the joints by forward kinematics down the chain, each
joint's local rotation R = Rz(z) Rx(x) Ry(y), composed parent to child, then turns the result
180 degrees about y (x and z negated) into the Kinect's camera frame: depth z of about 2.5 m, the
performer's left at negative x. The order was found by fitting every order against the Vicon
markers (the data set's README in ``$KINFILTER_DATA/uiprmd``). 30 Hz, no timestamps and no
tracking states stored. The joints the data set lacks (hands, hand tips, thumbs) come out as
Kinect v2's NotTracked: NaN with confidence 0.

Vicon (``Vicon/Positions/..._positions.txt[.gz]``): 39 Plug-in Gait skin markers x (x, y, z)
millimetres, z up, 100 Hz; (0, 0, 0) marks a lost marker.
"""

from __future__ import annotations

import gzip
import re
import warnings
import zlib
from pathlib import Path
from typing import Optional

import numpy as np

from kinfilter import _core
from kinfilter.formats.recording import Recording, file_error, numeric_rows

KINECT_RATE_HZ = 30.0
VICON_RATE_HZ = 100.0
# Joint i's parent in the file's 22-joint chain (-1: the root).
PARENTS = (-1, 0, 1, 2, 3, 4, 2, 6, 7, 8, 2, 10, 11, 12, 0, 14, 15, 16, 0, 18, 19, 20)
# The file's joints as Kinect v2 names them; None for the two collars and the stub below the
# neck, which the Kinect v2 layout has no joint for (they only carry the chain).
KINECT_V2_NAMES = (
    "SpineBase", "SpineMid", "SpineShoulder", None, "Neck", "Head",
    None, "ShoulderLeft", "ElbowLeft", "WristLeft", None, "ShoulderRight", "ElbowRight", "WristRight",
    "HipLeft", "KneeLeft", "AnkleLeft", "FootLeft", "HipRight", "KneeRight", "AnkleRight", "FootRight",
)
KINECT_COLUMNS = 3 * len(PARENTS)
MARKER_NAMES = (
    "LFHD", "RFHD", "LBHD", "RBHD", "C7", "T10", "CLAV", "STRN", "RBAK", "LSHO", "LUPA", "LELB", "LFRM", "LWRA",
    "LWRB", "LFIN", "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB", "RFIN", "LASI", "RASI", "LPSI", "RPSI", "LTHI",
    "LKNE", "LTIB", "LANK", "LHEE", "LTOE", "RTHI", "RKNE", "RTIB", "RANK", "RHEE", "RTOE",
)
_CM_PER_M = 100.0
_MM_PER_M = 1000.0
# A repetition's file name: mXX_sYY_eZZ_<kind>.txt, compressed or not.
_NAME = re.compile(r"^(m\d\d_s\d\d_e\d\d)_(positions|angles)\.txt(\.gz)?$")
_GZIP_MAGIC = b"\x1f\x8b"


def repetition_of(path: Path) -> str:
    """``mXX_sYY_eZZ`` of a UI-PRMD file name; ValueError naming ``path`` for any other name."""
    match = _NAME.match(Path(path).name)
    if match is None:
        raise ValueError(f"path: expected a UI-PRMD file named mXX_sYY_eZZ_positions.txt[.gz], got {Path(path).name!r}")
    return match.group(1)


def _text(path: Path) -> str:
    data = Path(path).read_bytes()
    if data.startswith(_GZIP_MAGIC):
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError, zlib.error) as error:
            raise file_error(path, f"not a readable gzip file ({error})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise file_error(path, "expected comma-separated numbers, got binary data") from None


def _table(path: Path, columns: int, what: str) -> np.ndarray:
    """(T, columns) from a comma-separated file, compressed or not; ValueError naming the file
    (and the line) for anything else."""
    try:  # numpy's C parser first (it reads gzip too); line by line only to name what is wrong
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # an empty table warns in numpy: it fails here instead
            rows = np.loadtxt(path, delimiter=",", ndmin=2, dtype=np.float64, comments=None, encoding="utf-8")
        if rows.shape[1] == columns and len(rows) > 0:
            return rows
    except (ValueError, UserWarning, OSError, EOFError, UnicodeDecodeError, zlib.error):
        pass
    kept = [(number, line.split(",")) for number, line in enumerate(_text(path).splitlines(), 1) if line.strip()]
    if not kept:
        raise file_error(path, f"expected {what} rows of {columns} numbers, got no data")
    return numeric_rows(path, [row for _, row in kept], [number for number, _ in kept], columns, what)


def _rotations(angles_deg: np.ndarray) -> np.ndarray:
    """(..., 3, 3) R = Rz(z) Rx(x) Ry(y) of (..., 3) Euler angles (x, y, z) in degrees."""
    x, y, z = np.moveaxis(np.radians(angles_deg), -1, 0)
    zero, one = np.zeros_like(x), np.ones_like(x)

    def matrix(rows):
        return np.stack([np.stack(row, -1) for row in rows], -2)

    rz = matrix([[np.cos(z), -np.sin(z), zero], [np.sin(z), np.cos(z), zero], [zero, zero, one]])
    rx = matrix([[one, zero, zero], [zero, np.cos(x), -np.sin(x)], [zero, np.sin(x), np.cos(x)]])
    ry = matrix([[np.cos(y), zero, np.sin(y)], [zero, one, zero], [-np.sin(y), zero, np.cos(y)]])
    return rz @ rx @ ry


def forward_kinematics(offsets_m: np.ndarray, angles_deg: np.ndarray) -> np.ndarray:
    """(T, 22, 3) joint positions in the file's world frame from (T, 22, 3) offsets (joint 0's
    absolute) and (T, 22, 3) local Euler angles: p_j = p_parent + R_parent p_offset,
    R_j = R_parent R_local(j), the root's R its own local rotation."""
    local = _rotations(angles_deg)
    world_rotation = np.empty_like(local)
    positions = np.empty_like(offsets_m)
    for joint, parent in enumerate(PARENTS):
        if parent < 0:
            world_rotation[:, joint] = local[:, joint]
            positions[:, joint] = offsets_m[:, joint]
            continue
        world_rotation[:, joint] = world_rotation[:, parent] @ local[:, joint]
        positions[:, joint] = positions[:, parent] + np.einsum("tij,tj->ti", world_rotation[:, parent],
                                                               offsets_m[:, joint])
    return positions


def angles_path(positions_path: Path) -> Path:
    """The Angles file of a repetition's Kinect Positions file: ``../Angles/mXX_sYY_eZZ_angles.txt[.gz]``."""
    positions_path = Path(positions_path)
    match = _NAME.match(positions_path.name)
    if match is None or match.group(2) != "positions":
        raise ValueError(f"path: expected a UI-PRMD Kinect file named mXX_sYY_eZZ_positions.txt[.gz], "
                         f"got {positions_path.name!r}")
    return positions_path.parent.parent / "Angles" / f"{match.group(1)}_angles.txt{match.group(3) or ''}"


def read_uiprmd(path: Path) -> Recording:
    """A repetition's Kinect joints in the Kinect v2 layout, camera frame, metres (see the module)."""
    path = Path(path)
    angles_file = angles_path(path)
    if not angles_file.is_file():
        raise ValueError(f"path: {str(path)!r} needs its Angles file, and {str(angles_file)!r} does not exist "
                         f"(UI-PRMD keeps Kinect/Positions and Kinect/Angles side by side)")
    offsets = _table(path, KINECT_COLUMNS, "UI-PRMD Kinect positions").reshape(-1, len(PARENTS), 3) / _CM_PER_M
    angles = _table(angles_file, KINECT_COLUMNS, "UI-PRMD Kinect angles").reshape(-1, len(PARENTS), 3)
    if len(angles) != len(offsets):
        raise file_error(angles_file, f"expected {len(offsets)} frames, those of {path.name}, got {len(angles)}")
    world = forward_kinematics(offsets, angles)
    camera = world * np.array([-1.0, 1.0, -1.0])  # 180 degrees about y
    profile = _core.profile("kinect_v2")
    names = tuple(profile.joint_names)
    frames = len(offsets)
    positions = np.full((frames, len(names), 3), np.nan)
    confidence = np.zeros((frames, len(names)))
    for joint, name in enumerate(KINECT_V2_NAMES):
        if name is not None:
            positions[:, names.index(name)] = camera[:, joint]
            confidence[:, names.index(name)] = 1.0
    return Recording(
        positions_m=positions,
        confidence=confidence,
        timestamps_s=np.arange(frames) / KINECT_RATE_HZ,
        profile="kinect_v2",
        joint_names=names,
        note="UI-PRMD stores no hands, hand tips or thumbs: they are NotTracked (NaN, confidence 0)",
    )


def read_uiprmd_vicon(path: Path) -> Recording:
    """A repetition's Vicon markers, metres, lab frame (z up); a lost marker NaN with confidence 0."""
    path = Path(path)
    rows = _table(path, 3 * len(MARKER_NAMES), "UI-PRMD Vicon markers").reshape(-1, len(MARKER_NAMES), 3)
    lost = np.all(rows == 0.0, axis=2) | ~np.isfinite(rows).all(axis=2)
    positions = rows / _MM_PER_M
    positions[lost] = np.nan
    return Recording(
        positions_m=positions,
        confidence=(~lost).astype(np.float64),
        timestamps_s=np.arange(len(rows)) / VICON_RATE_HZ,
        profile=None,
        joint_names=MARKER_NAMES,
    )


def guess(path: Path, head: bytes) -> Optional[str]:
    """"uiprmd" or "uiprmd_vicon" for a file named as UI-PRMD names them whose first row has the
    column count of its kind (66 for the Kinect, 117 for the Vicon), else None. The Kinect's
    Positions and Angles files have the same columns: only a Positions file is the reader's."""
    match = _NAME.match(Path(path).name)
    if match is None or match.group(2) != "positions":
        return None
    if head.startswith(_GZIP_MAGIC):
        try:
            head = zlib.decompressobj(16 + zlib.MAX_WBITS).decompress(head)
        except zlib.error:
            return None
    first = head.split(b"\n", 1)[0]
    try:
        columns = len([float(v) for v in first.split(b",")])
    except ValueError:
        return None
    return {KINECT_COLUMNS: "uiprmd", 3 * len(MARKER_NAMES): "uiprmd_vicon"}.get(columns)
