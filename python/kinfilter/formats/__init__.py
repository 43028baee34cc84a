"""Readers and writers of tracker, motion-capture and kinfilter's own files, one module per format.

``kinfilter.read(path)`` returns a :class:`Recording` whatever the format; ``format`` names the
reader when the file does not say enough about itself. ``kinfilter.write(path, trajectory,
profile)`` saves a filtered :class:`kinfilter.Trajectory` in the format its suffix names. Both
raise ValueError naming the file (and the line or frame, where one applies) for bad input.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable, Dict, List, Optional, Union

from kinfilter import _core
from kinfilter.formats import native
from kinfilter.formats.azure_kinect import (azure_kinect_csv_bodies, azure_kinect_json_bodies, read_azure_kinect_csv,
                                            read_azure_kinect_json)
from kinfilter.formats.bvh import UNITS_M, read_bvh, write_bvh
from kinfilter.formats.c3d import read_c3d, write_c3d
from kinfilter.formats.keraal_kinect import read_keraal_kinect
from kinfilter.formats.keraal_vicon import read_keraal_vicon
from kinfilter.formats.recording import Recording, check_profile_name, file_error, temporary_path
from kinfilter.formats.trc import read_trc, write_trc
from kinfilter.formats.uiprmd import guess as guess_uiprmd
from kinfilter.formats.uiprmd import read_uiprmd, read_uiprmd_vicon

READERS: Dict[str, Callable[..., Recording]] = {
    "keraal_kinect": read_keraal_kinect,
    "keraal_vicon": read_keraal_vicon,
    "uiprmd": read_uiprmd,
    "uiprmd_vicon": read_uiprmd_vicon,
    "azure_kinect_csv": read_azure_kinect_csv,
    "azure_kinect_json": read_azure_kinect_json,
    "bvh": read_bvh,
    "c3d": read_c3d,
    "trc": read_trc,
    "kinfilter_csv": native.read_csv,
    "kinfilter_npz": native.read_npz,
    "kinfilter_json": native.read_json,
}
FORMAT_NAMES = tuple(READERS)
# Which reader takes which option.
_OPTIONS = {"unit_m": ("bvh",), "body_id": ("azure_kinect_csv", "azure_kinect_json")}

WRITERS: Dict[str, Callable[[Path, object, str], None]] = {
    "csv": native.write_csv,
    "npz": native.write_npz,
    "json": native.write_json,
    "bvh": write_bvh,
    "c3d": write_c3d,
    "trc": write_trc,
}
OUTPUT_FORMATS = tuple(WRITERS)
# The formats whose files store one frame rate (their writers refuse timestamps that stray from it).
FIXED_RATE_FORMATS = ("bvh", "c3d", "trc")


def guess_format(path: Union[str, Path]) -> str:
    """The format a file's own content says it has; ValueError naming ``format`` when it does not."""
    path = Path(path)
    with open(path, "rb") as stream:
        head = stream.read(4096)
    uiprmd = guess_uiprmd(path, head)  # by its name and its first row's columns: its numbers say nothing else
    if uiprmd is not None:
        return uiprmd
    if head.startswith(b"PK"):
        return "kinfilter_npz"
    # A C3D file's first two bytes: the parameter block's number (normally 2) and 0x50.
    if len(head) >= 512 and head[1] == 0x50:
        return "c3d"
    text = head.decode("utf-8", errors="replace")
    first = text.split("\n", 1)[0].rstrip("\r")
    if first.strip().upper() == "HIERARCHY":
        return "bvh"
    if first.startswith("timestamp;") and "PELVIS (c)" in first:
        return "azure_kinect_csv"
    if first.startswith(native.CSV_TIME_COLUMN + ","):
        return "kinfilter_csv"
    if first.startswith("PathFileType"):
        return "trc"
    if text.lstrip().startswith("{"):
        if f'"{native.JSON_FORMAT_TAG}"' in text:
            return "kinfilter_json"
        if '"bone_list"' in text or '"k4abt_sdk_version"' in text or '"joint_names"' in text:
            return "azure_kinect_json"
    # KERAAL text files carry nothing but numbers: 25 joints x 7 (Kinect) or 17 targets x 7
    # (ART/Vicon) per row.
    try:
        columns = len([float(v) for v in first.split()])
    except ValueError:
        columns = 0
    if columns == 25 * 7:
        return "keraal_kinect"
    if columns == 17 * 7:
        return "keraal_vicon"
    raise ValueError(
        f"format: cannot tell the format of {str(path)!r} from its content; "
        f"pass format= one of {list(FORMAT_NAMES)}"
    )


def body_ids(path: Union[str, Path], format: Optional[str] = None) -> List[int]:
    """The body ids a multi-body file (Azure Kinect CSV or JSON) holds; empty for a format that
    holds one performer."""
    path = Path(path)
    name = guess_format(path) if format is None else format
    listing = {"azure_kinect_csv": azure_kinect_csv_bodies, "azure_kinect_json": azure_kinect_json_bodies}
    return listing[name](path) if name in listing else []


def several_bodies(path: Union[str, Path], format: Optional[str] = None) -> List[int]:
    """body_ids() of a file that holds more than one body, else empty: also when the file cannot
    be listed, which its reader then reports."""
    try:
        ids = body_ids(path, format)
    except (ValueError, OSError):
        return []
    return ids if len(ids) > 1 else []


def body_path(path: Path, body_id: int) -> Path:
    """Where one body's file of a multi-body recording goes: ``<stem>.body<ID><suffix>`` beside ``path``."""
    return path.with_name(f"{path.stem}.body{body_id}{path.suffix}")


def body_label(name: str, body_id: Optional[int]) -> str:
    """A recording's name in messages and tables, with the body of a file of several."""
    return name if body_id is None else f"{name} body {body_id}"


def read_bodies(path: Union[str, Path], format: Optional[str] = None) -> Dict[int, Recording]:
    """Every body of a multi-body file (Azure Kinect CSV or JSON) by id, each read as ``read``
    with its ``body_id`` reads it; ``kinfilter.multi.interleave`` makes them one tracker stream
    again. ValueError naming the file for a format that holds one performer."""
    ids = body_ids(path, format)
    if not ids:
        raise file_error(Path(path), "holds one performer, not bodies by id; read it with read()")
    return {body_id: read(path, format, body_id=body_id) for body_id in ids}


def read(path: Union[str, Path], format: Optional[str] = None, *, unit_m: Optional[float] = None,
         body_id: Optional[int] = None) -> Recording:
    """Reads a recording; ``format`` one of ``FORMAT_NAMES``, or None to guess it from the file.
    ``unit_m``: a BVH file's unit in metres (None: inferred, and ``Recording.note`` says which);
    ``body_id``: the body of an Azure Kinect file that holds several."""
    path = Path(path)
    if not path.is_file():
        what = "a folder" if path.is_dir() else "nothing"
        raise ValueError(f"path: expected an existing file, got {what} at {str(path)!r}")
    if path.stat().st_size == 0:
        raise file_error(path, "the file is empty")
    if format is not None and format not in READERS:
        raise ValueError(f"format: expected one of {list(FORMAT_NAMES)} or None, got {format!r}")
    name = guess_format(path) if format is None else format
    options = {"unit_m": unit_m, "body_id": body_id}
    for option, value in options.items():
        if value is not None and name not in _OPTIONS[option]:
            raise ValueError(f"{option}: applies to {list(_OPTIONS[option])} files, and {str(path)!r} is {name}")
    return READERS[name](path, **{k: v for k, v in options.items() if v is not None})


def output_format(path: Union[str, Path], format: Optional[str] = None) -> str:
    """The output format ``format`` names, or else the path's suffix; ValueError otherwise."""
    name = format if format is not None else Path(path).suffix.lower().lstrip(".")
    if name not in WRITERS:
        given = f"format {format!r}" if format is not None else f"the suffix of {str(path)!r}"
        raise ValueError(f"format: expected one of {list(OUTPUT_FORMATS)}, got {given}")
    return name


def write(path: Union[str, Path], trajectory, profile: str, format: Optional[str] = None) -> Path:
    """Writes a filtered trajectory (``Filter.filter_sequence``'s) of a ``profile``'s joints in
    ``format`` (one of ``OUTPUT_FORMATS``; None: the path's suffix). It is written under a
    temporary name in the same folder, then renamed: the path holds a whole file or none."""
    path = Path(path)
    name = output_format(path, format)
    check_profile_name(profile)
    joints = _core.profile(profile).joint_count
    if trajectory.positions_m.ndim != 3 or trajectory.positions_m.shape[1:] != (joints, 3):
        raise ValueError(f"trajectory: expected positions (T, {joints}, 3) of profile {profile!r}, "
                         f"got {trajectory.positions_m.shape}")
    temporary = temporary_path(path)
    try:
        WRITERS[name](temporary, trajectory, profile)
        os.replace(temporary, path)
    finally:
        if temporary.exists():
            temporary.unlink()
    return path


__all__ = ["FIXED_RATE_FORMATS", "FORMAT_NAMES", "OUTPUT_FORMATS", "READERS", "Recording", "UNITS_M", "WRITERS",
           "azure_kinect_json_bodies", "body_ids", "guess_format", "output_format", "read", "read_bodies", "write"]
