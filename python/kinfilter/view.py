"""The Rerun layout of kinfilter: where raw and filtered skeletons, their bone lengths, joint
angles and flags go in a recording, so that every path that shows a skeleton (``kinfilter view``
on a file, a filtered stream, live capture) logs to the same entities and colours.

Entities (all on the timelines ``frame``, the input frame's index, and ``time``, its timestamp):

- ``skeleton/<stream>``: the joints of a stream (``raw`` or ``filtered``) as points, in metres in
  the tracker's frame, coloured by confidence (raw) or by flag (filtered, see ``FLAG_COLOURS``);
- ``skeleton/<stream>/bones``: every bone of the profile (``SkeletonProfile.bones``) as a segment;
- ``series/bone_length/<bone>/<stream>``: the modelled bones' lengths, metres;
- ``series/joint_angle_deg/<angle>``: the filtered pose's joint angles, degrees;
- ``series/flags/<flag>``: how many joints carry each flag;
- ``skeleton/filtered/shapes/{spheres,capsules,boxes}`` (optional): the self-collision shapes of
  the filtered pose as the core places them (``SelfCollision.shapes``), red where they penetrate.

Rerun (``pip install 'kinfilter[view]'``) is imported here and nowhere else in the package.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Optional

import numpy as np

from kinfilter import _core

STREAMS = ("raw", "filtered")
FRAME_TIMELINE = "frame"
TIME_TIMELINE = "time"
# What a filtered joint shows, most telling first: a joint with several flags takes the colour of
# the first one it carries. RGB.
FLAG_COLOURS = (
    ("collision", (230, 40, 40)),
    ("depth_repaired", (140, 80, 255)),
    ("limited", (240, 140, 20)),
    ("out_of_reach", (200, 60, 200)),
    ("swap_repaired", (0, 200, 180)),
    ("distrusted", (255, 130, 170)),
    ("held", (240, 220, 40)),
    ("no_data", (120, 120, 120)),
    ("corrected", (40, 170, 240)),
    ("observed", (60, 200, 90)),
)
# Raw joints by the tracker's confidence in [0, 1]: below 0.5 (the default threshold of Eq. (1)),
# at least 0.5, and 1.
CONFIDENCE_COLOURS = ((0.0, (170, 40, 40)), (0.5, (240, 220, 40)), (1.0, (235, 235, 235)))
BONE_COLOURS = {"raw": (150, 150, 150), "filtered": (40, 120, 240)}
# Self-collision shapes, translucent (RGBA): clear of every checked segment, and penetrating one.
SHAPE_COLOURS = {False: (120, 180, 255, 70), True: (230, 40, 40, 160)}
SHAPE_ENTITIES = {"sphere": "spheres", "capsule": "capsules", "box": "boxes"}
JOINT_RADIUS_M = 0.015
BONE_RADIUS_M = 0.006
# Each profile's camera frame as Rerun names axes: Azure Kinect x right, y down, z forward; Kinect
# v2 camera space x to the sensor's left, y up, z forward, and so MediaPipe's landmarks as
# kinfilter.mediapipe_source gives them (kinfilter.camera_space); NiTE, OpenNI2's world, x right,
# y up, z forward.
VIEW_COORDINATES = {"azure_kinect": "RDF", "kinect_v2": "LUF", "openni": "RUF", "blazepose": "LUF"}


def _rerun():
    try:
        import rerun
    except ImportError as error:
        raise ImportError("kinfilter view draws with Rerun: pip install 'kinfilter[view]'") from error
    return rerun


def skeleton_entity(stream: str) -> str:
    """The entity of a stream's joints; its bones are the child ``bones``."""
    if stream not in STREAMS:
        raise ValueError(f"stream: expected one of {list(STREAMS)}, got {stream!r}")
    return f"skeleton/{stream}"


def flag_colours(flags: np.ndarray) -> np.ndarray:
    """(..., J) JointFlag bits -> (..., J, 3) uint8 RGB, by ``FLAG_COLOURS``."""
    flags = np.asarray(flags)
    out = np.zeros(flags.shape + (3,), np.uint8)
    unset = np.ones(flags.shape, bool)
    for name, colour in FLAG_COLOURS:
        hit = unset & ((flags & int(_core.JointFlag.__members__[name])) != 0)
        out[hit] = colour
        unset &= ~hit
    return out


def confidence_colours(confidence: np.ndarray) -> np.ndarray:
    """(..., J) confidence in [0, 1] -> (..., J, 3) uint8 RGB, by ``CONFIDENCE_COLOURS``."""
    confidence = np.asarray(confidence)
    out = np.zeros(confidence.shape + (3,), np.uint8)
    for low, colour in CONFIDENCE_COLOURS:
        out[confidence >= low] = colour
    return out


def modelled_bone_lengths(profile, positions: np.ndarray) -> np.ndarray:
    """(T, J, 3) positions -> (T, 8) lengths of the model's bones (``_core.bone_names()``)."""
    ends = profile.modelled_bones
    return np.stack([np.linalg.norm(positions[:, b] - positions[:, a], axis=-1) for a, b in ends], axis=1)


def blueprint(filtered: bool):
    """The viewer's layout: the skeletons overlaid in 3D beside each stream alone, and the time
    series below."""
    rr = _rerun()
    rrb = rr.blueprint
    spatial = [rrb.Spatial3DView(name="raw and filtered", origin="skeleton")]
    if filtered:
        spatial += [rrb.Spatial3DView(name=stream, origin=skeleton_entity(stream)) for stream in STREAMS]
    series = [rrb.TimeSeriesView(name="bone lengths (m)", origin="series/bone_length")]
    if filtered:
        series += [rrb.TimeSeriesView(name="joint angles (deg)", origin="series/joint_angle_deg"),
                   rrb.TimeSeriesView(name="joints per flag", origin="series/flags")]
    return rrb.Blueprint(rrb.Vertical(rrb.Horizontal(*spatial), rrb.Horizontal(*series), row_shares=[3, 2]))


class Layout:
    """Logs skeletons of one profile into a Rerun recording: whole sequences at once
    (``log_sequence``, Rerun's columnar API) or frame by frame (``log_frame``, for live streams)
    into the same entities."""

    def __init__(self, recording, profile) -> None:
        self.rr = _rerun()
        self.recording = recording
        self.profile = profile
        self.bones = np.array(profile.bones, dtype=int).reshape(-1, 2)
        self.bone_names = tuple(_core.bone_names())
        self.angle_names = tuple(_core.joint_angle_names())
        rr = self.rr
        recording.log("skeleton", getattr(rr.ViewCoordinates, VIEW_COORDINATES[profile.name]), static=True)
        for stream in STREAMS:
            # Static: the joint names show on hover without being repeated every frame.
            recording.log(skeleton_entity(stream), rr.Points3D.from_fields(
                labels=list(profile.joint_names), show_labels=False, radii=JOINT_RADIUS_M), static=True)
            recording.log(f"{skeleton_entity(stream)}/bones", rr.LineStrips3D.from_fields(
                colors=BONE_COLOURS[stream], radii=BONE_RADIUS_M), static=True)
            for bone in self.bone_names:
                recording.log(f"series/bone_length/{bone}/{stream}",
                              rr.SeriesLines(colors=BONE_COLOURS[stream], names=f"{bone} {stream}"), static=True)

    def _indexes(self, frames: np.ndarray, timestamps: np.ndarray) -> list:
        rr = self.rr
        return [rr.TimeColumn(FRAME_TIMELINE, sequence=frames), rr.TimeColumn(TIME_TIMELINE, duration=timestamps)]

    def log_sequence(self, stream: str, positions: np.ndarray, timestamps: np.ndarray, *,
                     confidence: Optional[np.ndarray] = None, flags: Optional[np.ndarray] = None,
                     joint_angles: Optional[np.ndarray] = None, first_frame: int = 0) -> None:
        """A stream's (T, J, 3) positions at (T,) timestamps (seconds), frames numbered from
        ``first_frame``; joints coloured by ``flags`` (T, J) if given, else by ``confidence``
        (T, J), else all as confident. ``joint_angles`` (T, A) radians for the filtered stream."""
        rr = self.rr
        positions = np.asarray(positions, np.float64)
        frames, joints = positions.shape[:2]
        if joints != self.profile.joint_count:
            raise ValueError(f"positions: expected {self.profile.joint_count} joints of profile "
                             f"'{self.profile.name}', got shape {positions.shape}")
        entity = skeleton_entity(stream)
        indexes = self._indexes(np.arange(first_frame, first_frame + frames), np.asarray(timestamps, np.float64))
        if flags is not None:
            colours = flag_colours(flags)
        else:
            colours = confidence_colours(np.ones((frames, joints)) if confidence is None else confidence)
        self.recording.send_columns(entity, indexes, rr.Points3D.columns(
            positions=positions.reshape(-1, 3), colors=colours.reshape(-1, 3)).partition([joints] * frames))
        strips = positions[:, self.bones]  # (T, B, 2, 3)
        self.recording.send_columns(f"{entity}/bones", indexes, rr.LineStrips3D.columns(
            strips=list(strips.reshape(-1, 2, 3))).partition([len(self.bones)] * frames))
        lengths = modelled_bone_lengths(self.profile, positions)
        for bone, column in zip(self.bone_names, lengths.T):
            self.recording.send_columns(f"series/bone_length/{bone}/{stream}", indexes,
                                        rr.Scalars.columns(scalars=column))
        if joint_angles is not None:
            for name, column in zip(self.angle_names, np.degrees(np.asarray(joint_angles).T)):
                self.recording.send_columns(f"series/joint_angle_deg/{name}", indexes, rr.Scalars.columns(scalars=column))
        if flags is not None:
            for name, bit in _core.JointFlag.__members__.items():
                counts = np.count_nonzero(np.asarray(flags) & int(bit), axis=1).astype(np.float64)
                self.recording.send_columns(f"series/flags/{name}", indexes, rr.Scalars.columns(scalars=counts))

    def log_shapes(self, collision, positions: np.ndarray, bone_lengths: np.ndarray, timestamps: np.ndarray, *,
                   first_frame: int = 0) -> None:
        """The self-collision shapes of filtered poses (T, J, 3), sized by each frame's bone lengths
        (T, 8) m, through ``collision`` (a ``_core.SelfCollision`` of the filter's config)."""
        from scipy.spatial.transform import Rotation

        rr = self.rr
        kinds = {"sphere": [], "capsule": [], "box": []}
        for pose, lengths in zip(np.asarray(positions, np.float64), np.asarray(bone_lengths, np.float64)):
            collision.set_bone_lengths(lengths.tolist())
            hit = {segment for pair in collision.colliding_pairs(pose) for segment in pair}
            frame = {kind: [] for kind in kinds}
            for shape in collision.shapes(pose):
                # A mesh is drawn as its bounding box.
                frame["box" if shape.kind == "mesh" else shape.kind].append((shape, shape.segment in hit))
            for kind, shapes in frame.items():
                kinds[kind].append(shapes)
        indexes = self._indexes(np.arange(first_frame, first_frame + len(positions)), np.asarray(timestamps, np.float64))
        entity = f"{skeleton_entity('filtered')}/shapes"
        for kind, frames in kinds.items():
            flat = [entry for shapes in frames for entry in shapes]
            if not flat:
                continue
            colours = [SHAPE_COLOURS[hit] for _, hit in flat]
            rotations = np.array([shape.rotation for shape, _ in flat])
            quaternions = Rotation.from_matrix(rotations).as_quat()  # x, y, z, w as Rerun takes them
            centers = np.array([shape.center for shape, _ in flat])
            if kind == "sphere":
                columns = rr.Ellipsoids3D.columns(
                    centers=centers, half_sizes=np.repeat([[shape.radius_m] for shape, _ in flat], 3, axis=1),
                    colors=colours)
            elif kind == "capsule":
                lengths = np.array([shape.length_m for shape, _ in flat])
                # Rerun's capsule starts at its translation and runs along its local z.
                columns = rr.Capsules3D.columns(
                    lengths=lengths, radii=[shape.radius_m for shape, _ in flat],
                    translations=centers - 0.5 * lengths[:, None] * rotations[:, :, 2],
                    quaternions=quaternions, colors=colours)
            else:
                columns = rr.Boxes3D.columns(centers=centers, half_sizes=[shape.half_size_m for shape, _ in flat],
                                             quaternions=quaternions, colors=colours)
            self.recording.send_columns(f"{entity}/{SHAPE_ENTITIES[kind]}", indexes,
                                        columns.partition([len(shapes) for shapes in frames]))

    def log_frame(self, stream: str, frame: int, t_s: float, positions: np.ndarray, *,
                  confidence: Optional[np.ndarray] = None, flags: Optional[np.ndarray] = None,
                  joint_angles: Optional[np.ndarray] = None) -> None:
        """One frame of a stream, as ``log_sequence`` with T = 1 (a live stream)."""
        self.log_sequence(stream, np.asarray(positions)[None], np.array([t_s], np.float64),
                          confidence=None if confidence is None else np.asarray(confidence)[None],
                          flags=None if flags is None else np.asarray(flags)[None],
                          joint_angles=None if joint_angles is None else np.asarray(joint_angles)[None],
                          first_frame=frame)


def has_display() -> bool:
    """Whether a viewer window could open here (an X11 or Wayland display, or macOS / Windows)."""
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def view_recording(path, *, filtered: bool = False, shapes: bool = False, save: Optional[Path] = None,
                   config=None, format: Optional[str] = None, body_id: Optional[int] = None) -> Optional[Path]:
    """Shows a tracker recording in Rerun: its raw skeleton and, with ``filtered``, kinfilter's
    output of it (``kinfilter.Filter(profile, config).filter_sequence``). With ``save``, or
    without a display (then ``<recording name>.rrd`` in the working folder), the recording goes
    to that ``.rrd`` file and its path is returned; else a viewer is spawned and None returned.
    ``shapes`` adds the filtered poses' self-collision shapes (it implies ``filtered``); ``body_id``
    picks the body of an Azure Kinect file that holds several (its default file is then
    ``<recording name>.body<ID>.rrd``)."""
    from kinfilter.filter import Filter
    from kinfilter.formats import body_label, body_path, read

    filtered = filtered or shapes
    recording = read(path, format=format, body_id=body_id)
    if recording.profile is None:
        raise ValueError(f"path: {str(path)!r} holds no tracker skeleton (no kinfilter profile), nothing to view")
    if save is None and not has_display():
        save = Path(Path(path).stem + ".rrd")
        if body_id is not None:
            save = body_path(save, body_id)
    f = Filter(recording.profile, config) if filtered else None
    trajectory = None if f is None else f.filter_sequence(recording.positions_m, recording.confidence,
                                                           recording.timestamps_s)
    collision = None
    if shapes:
        model = _core.BodyModel.from_lengths(trajectory.bone_lengths_m[0].tolist())
        collision = _core.SelfCollision(_core.profile(recording.profile), model, f.config.core().collision)
    return log_recording(recording, trajectory, f"kinfilter view {body_label(Path(path).name, body_id)}", save=save,
                         collision=collision)


def log_recording(recording, trajectory=None, name: str = "kinfilter", *, save: Optional[Path] = None,
                  collision=None) -> Optional[Path]:
    """Logs a recording's raw skeleton and, given, its filtered ``trajectory`` (of
    ``Filter.filter_sequence``) in this module's layout: to the ``.rrd`` file ``save`` (returned),
    or to a spawned viewer (None returned). ``collision``: a ``_core.SelfCollision`` whose shapes
    are drawn on the filtered poses."""
    rr = _rerun()
    profile = _core.profile(recording.profile)
    stream = rr.RecordingStream("kinfilter", recording_id=name)
    if save is not None:
        save = Path(save)
        stream.save(save, default_blueprint=blueprint(trajectory is not None))
    else:
        stream.spawn(default_blueprint=blueprint(trajectory is not None))
    layout = Layout(stream, profile)
    layout.log_sequence("raw", recording.positions_m, recording.timestamps_s, confidence=recording.confidence)
    if trajectory is not None:
        layout.log_sequence("filtered", trajectory.positions_m, trajectory.timestamps_s, flags=trajectory.flags,
                            joint_angles=trajectory.joint_angles_rad)
        if collision is not None:
            layout.log_shapes(collision, trajectory.positions_m, trajectory.bone_lengths_m, trajectory.timestamps_s)
    stream.flush()
    stream.disconnect()
    return save


__all__ = ["FLAG_COLOURS", "Layout", "STREAMS", "blueprint", "has_display", "log_recording", "skeleton_entity",
           "view_recording"]
