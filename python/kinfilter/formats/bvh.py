"""Biovision Hierarchy (BVH) motion files: read into joint positions by forward kinematics, and
written from a filtered trajectory.

The hierarchy gives each joint an offset from its parent and a list of channels; each motion row
gives the channel values (positions in file units, rotations in degrees). A joint's local
transform is its translation followed by its rotation channels applied in the order listed
(R = R_c1 R_c2 R_c3); its translation is its OFFSET, or its position channels where it has them
(in place of the OFFSET, as bvhio and Blender read a root's). A joint's world transform is its
parent's times its own. End sites carry no channels and are not joints; they are left out.

Units: ``unit_m`` is one file unit in metres. When it is not given, the reader takes the unit of
``UNITS_M`` that makes the skeleton's rest pose closest to a standing adult's size, and its
``note`` says which it took.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from kinfilter import _core
from kinfilter.formats.recording import Recording, constant_interval_s, file_error, numeric_rows, text_lines
from kinfilter.formats.skeletons import HIERARCHIES, map_onto_profile

_AXES = {"Xrotation": 0, "Yrotation": 1, "Zrotation": 2}
_POSITIONS = {"Xposition": 0, "Yposition": 1, "Zposition": 2}

# BVH files come in these units; "cmu" is the CMU database's own (its ASF skeletons' length unit,
# 1/0.45 inch: its original BVH conversions are about 18 times larger than metres).
UNITS_M: Dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "cmu": 0.0254 / 0.45}
# The size the unit inference aims at: the extent of a standing adult's joints (feet to head).
_TYPICAL_EXTENT_M = 1.6


def _rotation(axis: int, angle_rad: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    r = np.zeros(angle_rad.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    r[..., axis, axis] = 1.0
    r[..., i, i] = c
    r[..., j, j] = c
    r[..., i, j] = -s
    r[..., j, i] = s
    return r


def read_bvh(path: Path, unit_m: Optional[float] = None, mapped: bool = True) -> Recording:
    """``unit_m``: the length of one file unit in metres, or None to infer it from the skeleton's
    size. ``mapped``: put a skeleton that a named mapping fits (``skeletons.MAPPINGS``) into that
    profile's layout, so it filters as it is; False keeps the file's own joints."""
    if unit_m is not None and not (isinstance(unit_m, (int, float)) and math.isfinite(unit_m) and unit_m > 0):
        raise ValueError(f"unit_m: expected a positive length in metres, got {unit_m!r}")
    lines = text_lines(path)
    numbered = [(n + 1, line.split()) for n, line in enumerate(lines) if line.strip()]
    if not numbered or numbered[0][1] != ["HIERARCHY"]:
        raise file_error(path, "a BVH file starts with HIERARCHY", line=numbered[0][0] if numbered else 1)
    names: List[str] = []
    parents: List[int] = []
    offsets: List[np.ndarray] = []
    channels: List[List[str]] = []
    stack: List[int] = []
    in_end_site = False
    k = 1
    while k < len(numbered) and numbered[k][1][0] != "MOTION":
        line, tokens = numbered[k]
        key = tokens[0]
        try:
            if key in ("ROOT", "JOINT"):
                names.append(tokens[1])
                parents.append(stack[-1] if stack else -1)
            elif key == "End":
                in_end_site = True
            elif key == "{":
                if not in_end_site:
                    stack.append(len(names) - 1)
            elif key == "}":
                if in_end_site:
                    in_end_site = False
                else:
                    stack.pop()
            elif key == "OFFSET":
                if not in_end_site:
                    offsets.append(np.array([float(v) for v in tokens[1:4]]))
            elif key == "CHANNELS":
                count = int(tokens[1])
                if len(tokens) != 2 + count or any(c not in _AXES and c not in _POSITIONS for c in tokens[2:]):
                    raise ValueError
                channels.append(tokens[2:])
            else:
                raise ValueError
        except (ValueError, IndexError):
            raise file_error(path, f"unexpected BVH hierarchy line {' '.join(tokens)!r}", line=line) from None
        k += 1
    if k >= len(numbered) or not names or len(offsets) != len(names) or len(channels) != len(names) or stack:
        raise file_error(path, "the BVH hierarchy is incomplete (no MOTION section, or a joint without "
                         "OFFSET or CHANNELS)", line=numbered[min(k, len(numbered) - 1)][0])
    header = numbered[k + 1:k + 3]
    if (len(header) != 2 or header[0][1][:1] != ["Frames:"] or header[1][1][:2] != ["Frame", "Time:"]):
        raise file_error(path, "expected 'Frames: N' and 'Frame Time: S' after MOTION", line=numbered[k][0] + 1)
    try:
        frames = int(header[0][1][1])
        frame_time_s = float(header[1][1][2])
    except (ValueError, IndexError):
        raise file_error(path, "expected 'Frames: N' and 'Frame Time: S' after MOTION", line=header[0][0]) from None
    if not frame_time_s > 0:
        raise file_error(path, f"expected a positive frame time, got {frame_time_s}", line=header[1][0])
    rows = numbered[k + 3:]
    width = sum(len(c) for c in channels)
    if len(rows) != frames or frames == 0:
        raise file_error(path, f"the BVH declares {frames} frames, got {len(rows)} motion rows",
                         line=rows[-1][0] if rows else header[1][0])
    values = numeric_rows(path, [r for _, r in rows], [n for n, _ in rows], width, "BVH motion")
    bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
    if len(bad):
        raise file_error(path, "expected finite channel values", line=rows[int(bad[0])][0])
    positions = _forward_kinematics(parents, np.array(offsets), channels, values)
    note = ""
    if unit_m is None:
        unit_name, unit_m = _infer_unit(parents, np.array(offsets))
        note = (f"BVH unit taken as {unit_name} ({unit_m:g} m) from the skeleton's size; "
                f"pass unit_m= if it is another")
    recording = Recording(
        positions_m=positions * unit_m,
        confidence=np.ones((frames, len(names))),
        timestamps_s=np.arange(frames) * frame_time_s,
        profile=None,
        joint_names=tuple(names),
        note=note,
    )
    return map_onto_profile(recording) if mapped else recording


def _forward_kinematics(parents, offsets, channels, values) -> np.ndarray:
    frames = len(values)
    world_r = np.zeros((len(parents), frames, 3, 3))
    world_p = np.zeros((len(parents), frames, 3))
    column = 0
    for joint, (parent, offset, joint_channels) in enumerate(zip(parents, offsets, channels)):
        local_p = np.tile(offset, (frames, 1))
        local_r = np.tile(np.eye(3), (frames, 1, 1))
        for name in joint_channels:
            v = values[:, column]
            column += 1
            if name in _POSITIONS:
                local_p[:, _POSITIONS[name]] = v
            else:
                local_r = local_r @ _rotation(_AXES[name], np.radians(v))
        if parent < 0:
            world_r[joint], world_p[joint] = local_r, local_p
        else:
            world_r[joint] = world_r[parent] @ local_r
            world_p[joint] = world_p[parent] + np.einsum("tij,tj->ti", world_r[parent], local_p)
    return np.ascontiguousarray(world_p.transpose(1, 0, 2))


def _infer_unit(parents, offsets) -> tuple:
    """The unit of ``UNITS_M`` nearest (by ratio) to a standing adult's extent for the rest pose."""
    rest = np.zeros_like(offsets)
    for joint, parent in enumerate(parents):
        rest[joint] = offsets[joint] + (rest[parent] if parent >= 0 else 0.0)
    extent = float(np.max(rest.max(axis=0) - rest.min(axis=0)))
    if not extent > 0:
        raise ValueError("the BVH skeleton has no extent to infer its unit from; pass unit_m=")
    name = min(UNITS_M, key=lambda u: abs(math.log(extent * UNITS_M[u] / _TYPICAL_EXTENT_M)))
    return name, UNITS_M[name]


# Writing. Every joint gets position and rotation channels: rotations carry the pose (a joint's
# rotation turns its rest bone onto its filtered bone), positions make the forward kinematics give
# back every filtered joint exactly, also where the tracker's own torso or the learner's changing
# lengths do not keep a segment rigid. OFFSETs are the rest pose: the learned bone lengths.
_CHANNELS = "Xposition Yposition Zposition Zrotation Xrotation Yrotation"


def _frames(primary: np.ndarray, side: np.ndarray) -> np.ndarray:
    """(T, 3, 3) right-handed frames with y along ``primary`` and x along ``side`` made
    orthogonal to it; NaN where either is degenerate."""
    with np.errstate(invalid="ignore", divide="ignore"):  # degenerate frames become NaN, by design
        y = primary / np.linalg.norm(primary, axis=-1, keepdims=True)
        z = np.cross(side, y)
        z /= np.linalg.norm(z, axis=-1, keepdims=True)
    x = np.cross(y, z)
    return np.stack([x, y, z], axis=-1)


def _times_constant(stack: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """(T, 3, 3) stack times one (3, 3) matrix, column by column: numpy's broadcast matmul (and
    BLAS, when its threads share one core) take ten times longer on an hour of frames."""
    return stack[..., 0:1] * matrix[0] + stack[..., 1:2] * matrix[1] + stack[..., 2:3] * matrix[2]


def _transposed_times(stack: np.ndarray, other: np.ndarray) -> np.ndarray:
    """stack[t].T @ other[t] for every t (other (T, 3, 3) or (T, 3))."""
    transposed = stack.transpose(0, 2, 1)
    return np.matmul(transposed, other) if other.ndim == 3 else np.matmul(transposed, other[..., None])[..., 0]


def _euler_zxy_deg(r: np.ndarray) -> np.ndarray:
    """Angles (T, 3) in degrees (z, x, y) with r = Rz Rx Ry, the channel order written."""
    x = np.arcsin(np.clip(r[:, 2, 1], -1.0, 1.0))
    z = np.arctan2(-r[:, 0, 1], r[:, 1, 1])
    y = np.arctan2(-r[:, 2, 0], r[:, 2, 2])
    return np.degrees(np.stack([z, x, y], axis=1))


def write_bvh(path: Path, trajectory, profile_name: str) -> None:
    """The trajectory's positions at its constant rate; the rest pose's modelled bones at the
    lengths the learner ended with (its last row of ``bone_lengths``)."""
    profile = _core.profile(profile_name)
    names = list(profile.joint_names)
    tree = HIERARCHIES[profile_name]
    children: Dict[str, List[str]] = {j: [c for c, p in tree if p == j] for j, _ in tree}
    if trajectory.bone_lengths_m is None:
        raise ValueError("trajectory: a BVH's rest pose needs the learned bone lengths, which "
                         "filter_sequence's trajectory has (flush's has none)")
    p = trajectory.positions_m
    frames = len(p)
    bone_lengths_m = trajectory.bone_lengths_m[-1]
    # The trunk's left-right line fixes each frame's twist about its bone.
    left_hip, right_hip = profile.limbs[_core.Limb.leg_left].root, profile.limbs[_core.Limb.leg_right].root
    side = p[:, left_hip] - p[:, right_hip]
    world = {}
    for joint, parent in tree:
        j = names.index(joint)
        inherited = world[parent] if parent else np.tile(np.eye(3), (frames, 1, 1))
        if not children[joint]:
            world[joint] = inherited
            continue
        frame = _frames(p[:, names.index(children[joint][0])] - p[:, j], side)
        world[joint] = np.where(np.isfinite(frame).all(axis=(1, 2))[:, None, None], frame, inherited)
    # Rest pose: the first frame's bones, seen from its root (so the rest stands as the performer
    # first stood), each modelled bone at its learned length.
    root = tree[0][0]
    to_rest = world[root][0].T
    rest_world = {j: to_rest @ world[j][0] for j, _ in tree}
    learned = {}
    for limb, chain in enumerate(profile.limbs):
        learned[names[chain.middle]] = bone_lengths_m[2 * limb]
        learned[names[chain.end]] = bone_lengths_m[2 * limb + 1]
    offsets = {root: np.zeros(3)}
    for joint, parent in tree[1:]:
        bone = to_rest @ (p[0, names.index(joint)] - p[0, names.index(parent)])
        length = np.linalg.norm(bone)
        if joint in learned and length > 0:
            bone *= learned[joint] / length
        offsets[joint] = bone  # at rest every rotation is the identity: offsets in the rest axes
    # Channels: each joint's rotation from its rest (its BVH world rotation), in its parent's axes.
    bvh_world = {j: _times_constant(world[j], rest_world[j].T) for j, _ in tree}
    columns = []
    for joint, parent in tree:
        j = names.index(joint)
        if parent:
            translation = _transposed_times(bvh_world[parent], p[:, j] - p[:, names.index(parent)])
            local = _transposed_times(bvh_world[parent], bvh_world[joint])
        else:
            translation, local = p[:, j], bvh_world[joint]
        columns += [translation, _euler_zxy_deg(local)]
    motion = np.concatenate(columns, axis=1)
    frame_time_s = constant_interval_s(trajectory.timestamps_s, "BVH")
    with open(path, "w", encoding="utf-8") as out:
        out.write("HIERARCHY\n")
        stack: List[str] = []
        for joint, parent in tree:
            while stack and stack[-1] != parent:
                out.write("\t" * (len(stack) - 1) + "}\n")
                stack.pop()
            indent = "\t" * len(stack)
            out.write(f"{indent}{'ROOT' if not parent else 'JOINT'} {joint}\n{indent}{{\n")
            o = offsets[joint]
            out.write(f"{indent}\tOFFSET {o[0]:.6f} {o[1]:.6f} {o[2]:.6f}\n{indent}\tCHANNELS 6 {_CHANNELS}\n")
            if not children[joint]:
                out.write(f"{indent}\tEnd Site\n{indent}\t{{\n{indent}\t\tOFFSET 0.000000 0.050000 0.000000\n"
                          f"{indent}\t}}\n")
            stack.append(joint)
        while stack:
            out.write("\t" * (len(stack) - 1) + "}\n")
            stack.pop()
        out.write(f"MOTION\nFrames: {frames}\nFrame Time: {frame_time_s:.9f}\n")
        np.savetxt(out, motion, fmt="%.6f", delimiter=" ")

