"""The user's entry point: a streaming and batch filter over one tracked person."""

from __future__ import annotations

import dataclasses
from typing import Mapping, Optional, Sequence, Union

import numpy as np

from kinfilter import _core
from kinfilter._renamed import renamed
from kinfilter.anthropometry import HeightEstimate
from kinfilter.config import Config
from kinfilter.learner import LearnedSequence, LimbLearner

BONE_NAMES: tuple = tuple(_core.bone_names())
JOINT_ANGLE_NAMES: tuple = tuple(_core.joint_angle_names())


def time_span(timestamps: np.ndarray) -> str:
    """A sequence's first and last time, for the summaries that stand in for the arrays."""
    return f"{timestamps[0]:.3f}-{timestamps[-1]:.3f} s" if len(timestamps) else "no time"


@dataclasses.dataclass(frozen=True, repr=False)
class Pose:
    """One filtered pose.

    positions_m: (J, 3) metres, the input's joint layout.
    joint_angles_rad: (A,) radians, named by ``Filter.joint_angle_names``.
    flags: (J,) ``kinfilter.JointFlag`` bits saying what happened to each joint.
    t_s: the pose's time in seconds (the input frame's, behind the newest by the spline delay).
    tracker_id: the id the tracker gave the body in that frame (``MultiFilter``, which keys its
    output by the performer's first id), or None (a ``Filter`` is given no ids).
    """

    positions_m: np.ndarray
    joint_angles_rad: np.ndarray
    flags: np.ndarray
    t_s: float
    tracker_id: Optional[int] = None

    positions = renamed("positions", "positions_m")
    joint_angles = renamed("joint_angles", "joint_angles_rad")

    def __repr__(self) -> str:  # a summary: the arrays' numbers would fill the screen
        return f"Pose(t_s={self.t_s:.3f}, {len(self.positions_m)} joints)"


@dataclasses.dataclass(frozen=True, repr=False)
class Trajectory:
    """A filtered sequence: positions_m (T, J, 3) m, joint_angles_rad (T, A) rad, flags (T, J),
    timestamps_s (T,) s. At the input rate there is one pose per input frame, at its timestamp.

    From ``filter_sequence`` also: ``bone_lengths_m`` (T_in, 8) m, the model's length of each bone
    (``Filter.bone_names``) at each *input* frame, and ``learning``, the learner's pass (None
    with ``learn=False``). ``flush`` leaves both None. ``tracker_ids`` (T,): each pose's
    ``Pose.tracker_id`` (``MultiFilter``), else None."""

    positions_m: np.ndarray
    joint_angles_rad: np.ndarray
    flags: np.ndarray
    timestamps_s: np.ndarray
    bone_lengths_m: Optional[np.ndarray] = None
    learning: Optional[LearnedSequence] = None
    tracker_ids: Optional[np.ndarray] = None

    positions = renamed("positions", "positions_m")
    joint_angles = renamed("joint_angles", "joint_angles_rad")
    timestamps = renamed("timestamps", "timestamps_s")
    bone_lengths = renamed("bone_lengths", "bone_lengths_m")

    def __repr__(self) -> str:
        return (f"Trajectory({len(self.timestamps_s)} poses x {self.positions_m.shape[1]} joints, "
                f"{time_span(self.timestamps_s)})")


def _real_array(value, name: str) -> np.ndarray:
    """A real array as C-contiguous float64; its shape and values are the core's to judge."""
    try:
        array = value if type(value) is np.ndarray else np.asarray(value)
    except ValueError as error:  # nested lists of unequal lengths: numpy's words lack the name
        raise ValueError(f"{name}: expected a rectangular array of numbers ({error})") from None
    if array.dtype.kind not in "iuf":
        raise ValueError(f"{name}: expected a real numeric array, got dtype {array.dtype}")
    return np.ascontiguousarray(array, dtype=np.float64)


def _check_depth(depth) -> None:
    """ValueError naming ``depth`` unless it is a ``kinfilter.DepthImage`` or None (the frame
    checked its array and camera when it was made)."""
    if depth is not None and not isinstance(depth, _core.DepthImage):
        raise ValueError(f"depth: expected a kinfilter.DepthImage (a uint16 millimetre map with its "
                         f"DepthIntrinsics) or None, got {type(depth).__name__}")


def _optional_real_array(value, name: str) -> Optional[np.ndarray]:
    return None if value is None else _real_array(value, name)


class Filter:
    """Algorithm 1 of Calderita et al. (2013) over one tracked person, with the performer's bone
    lengths learned online by Algorithm 2 (``kinfilter.learner``).

    Parameters
    ----------
    profile:
        Skeleton profile name (see ``kinfilter.profile_names()``).
    config:
        A :class:`kinfilter.config.Config`, a mapping of its fields, or None for the defaults.
    bone_lengths:
        Bone lengths in metres, by bone name (all of ``Filter.bone_names``) or as a sequence in
        that order. With ``learn=True`` they are the lengths until a bone is observed; with
        ``learn=False`` the model keeps them. None: Contini's lengths of the estimated height
        (learning) or of ``config.height_m`` (fixed).
    learn:
        Learn the bone lengths from the input (default); False keeps them fixed.
    floor_plane:
        (a, b, c, d) of the floor, a x + b y + c z + d = 0 in the input's frame (Kinect v2 and
        Azure Kinect report one), for the height estimate; None estimates the floor.
    trunk_references:
        The trunk's references each stream starts from (``Filter.trunk_references`` of a filter
        that learned them, or a performer file's: ``kinfilter.load_performer``); None learns
        them in each stream.
    """

    bone_names = BONE_NAMES
    joint_angle_names = JOINT_ANGLE_NAMES

    def __init__(
        self,
        profile: str,
        config: Union[Config, Mapping, None] = None,
        bone_lengths: Union[Mapping[str, float], Sequence[float], None] = None,
        *,
        learn: bool = True,
        floor_plane: Optional[Sequence[float]] = None,
        trunk_references: Optional[_core.TrunkReferences] = None,
    ) -> None:
        if config is not None and not isinstance(config, (Config, Mapping)):
            raise ValueError(f"config: expected a Config, a mapping of its fields or None, got {type(config).__name__}")
        self.config = config if isinstance(config, Config) else Config.from_mapping(config or {})
        if not isinstance(profile, str):
            raise ValueError(f"profile: expected a profile name ({', '.join(_core.profile_names())}), got {profile!r}")
        self.profile = _core.profile(profile)
        if not isinstance(learn, bool):
            raise ValueError(f"learn: expected True or False, got {learn!r}")
        if floor_plane is not None and not learn:
            raise ValueError("floor_plane: only the learner's height estimate uses it, and learn=False")
        given = None if bone_lengths is None else _bone_array(bone_lengths)
        # The performer's state has one owner each: the learner holds what was learned (lengths,
        # height, its frame count), the core the stream (clock, spline history) and the lengths
        # in use, which are the learner's (or the fixed ones). reset, flush and filter_sequence
        # below change both together.
        self._learner = LimbLearner(self.profile, self.config, given, floor_plane) if learn else None
        if self._learner is not None:
            model = _core.BodyModel.from_lengths(self._learner.bone_lengths_m.tolist())
        elif given is not None:
            model = _core.BodyModel.from_lengths(given)
        else:
            model = _core.BodyModel.from_height(self.config.height_m)
        if trunk_references is not None:
            if not isinstance(trunk_references, _core.TrunkReferences):
                raise ValueError(f"trunk_references: expected a kinfilter TrunkReferences (Filter.trunk_references) "
                                 f"or None, got {type(trunk_references).__name__}")
            model = model.with_trunk_references(trunk_references)
        # Streaming returns one pose per input frame; a requested output rate is for sequences.
        streaming = dataclasses.replace(self.config, output_rate_hz=0.0)
        self._core = _core.PoseFilter(self.profile, model, streaming.core())
        self._core_lengths = None  # the learner's lengths array the core was last given
        self._ended = False  # flush or filter_sequence ended the stream: the next frame begins anew
        self._ended_trunk = None  # the trunk references the ended stream had
        self._all_tracked = np.ones(self.profile.joint_count)

    @property
    def learn(self) -> bool:
        return self._learner is not None

    @property
    def joint_names(self) -> tuple:
        return tuple(self.profile.joint_names)

    @property
    def bone_lengths_m(self) -> dict:
        """The model's current bone lengths in metres, by bone name: after ``flush`` or
        ``filter_sequence``, those the stream ended with."""
        return dict(zip(BONE_NAMES, self._core.model.bone_lengths_m))

    @property
    def trunk_references(self) -> _core.TrunkReferences:
        """The trunk's references the clavicle and neck tests learn (each shoulder's place from
        the neck, the shoulders' distance from the pelvis), as the stream has learned them: after
        ``flush`` or ``filter_sequence``, those the stream ended with. A performer file keeps them
        (``kinfilter.save_performer``)."""
        return self._ended_trunk if self._ended else self._core.trunk_references

    bone_lengths = renamed("bone_lengths", "bone_lengths_m")

    @property
    def height(self) -> Optional[HeightEstimate]:
        """The learner's height estimate so far (None with ``learn=False``)."""
        return None if self._learner is None else self._learner.height

    def update(self, positions, confidence=None, t_s: Optional[float] = None,
               depth: Optional[_core.DepthImage] = None) -> Optional[Pose]:
        """Filters one frame: ``positions`` (J, 3) m, ``confidence`` (J,) in [0, 1] or None for
        all tracked, ``t_s`` seconds or None for the default clock. ``depth``: the
        ``kinfilter.DepthImage`` (millimetres, with the camera's ``DepthIntrinsics``) that came
        with the frame, in the camera frame of ``positions``, for the depth check (a joint in
        front of the surface the camera saw is moved back along its ray, ``JointFlag.depth_repaired``),
        or None. The learner sees the frame first, so the model solves it with lengths that
        include it. Returns the pose the interpolation's delay released (its own ``t_s`` is
        older), or None while it fills. A rejected frame raises ValueError and leaves the filter
        as it was."""
        p, c = _real_array(positions, "positions"), _optional_real_array(confidence, "confidence")
        _check_depth(depth)
        if t_s is not None and type(t_s) is not float:
            if isinstance(t_s, (bool, np.bool_)) or not isinstance(t_s, (int, float, np.integer, np.floating)):
                raise ValueError(f"t_s: expected a number of seconds or None, got {type(t_s).__name__}")
            try:
                t_s = float(t_s)
            except OverflowError:  # an int beyond any float, 10**400
                raise ValueError(f"t_s = {t_s!r}, expected a finite time in seconds") from None
        check_streaming_rate(self.config)
        if self._learner is None:
            released = self._core.update(p, c, t_s, depth)
            self._ended = False
        else:  # one call a frame: the core runs the learner's stage (_learn_frame) once it accepts the frame
            released = self._core.update(p, c, t_s, depth, self._learn_frame, self.config.learn_confidence_threshold)
        return _pose(released[0]) if released else None

    def _learn_frame(self, observed_m: np.ndarray, positions: np.ndarray, confidence: Optional[np.ndarray]):
        """The learner's stage of a frame the core has accepted (so a rejected frame changes
        nothing), before the core solves it: the lengths to solve it with, or None while they
        stay the ones the core has."""
        if self._ended:  # a new stream: the learner starts afresh, as a new filter's does
            self._learner.reset()
            self._ended = False
        lengths = self._learner.update_observed(observed_m, positions, self._all_tracked if confidence is None else confidence)
        if lengths is self._core_lengths:  # the same array while the lengths stay
            return None
        self._core_lengths = lengths  # the core sets them (the learner's lengths are always valid ones)
        return lengths

    def flush(self) -> Trajectory:
        """The poses still held back by the interpolation's delay; the stream then ends: the
        next frame begins a new one, as in a new filter (``bone_lengths`` and ``height`` report
        the ended stream's until then)."""
        self._ended_trunk = self._core.trunk_references
        poses = self._core.flush()
        self._ended = True
        return _trajectory_from_poses(poses, self.profile.joint_count)

    def filter_sequence(self, positions, confidence=None, timestamps=None) -> Trajectory:
        """Filters a whole recording as one stream from a fresh state: the learner makes one
        causal pass over the input (the same per-frame lengths as streaming), then the core runs
        once over the sequence in C++ (GIL released). The filter then stands as after ``flush``
        at the recording's end (a stream in progress is dropped; flush it first).
        ``positions`` (T, J, 3) m, ``confidence`` (T, J) or None, ``timestamps`` (T,) s or None."""
        p, c = _real_array(positions, "positions"), _optional_real_array(confidence, "confidence")
        t = _optional_real_array(timestamps, "timestamps")
        batch = _core.PoseFilter(self.profile, self._core.model, self.config.core())
        learning = None
        if self._learner is not None:
            batch.check_sequence(p, c, t)  # before the learner reads the arrays
            learner = self._learner.fresh()
            learning = learner.learn(p, np.ones(p.shape[:2]) if c is None else c)
            lengths = learning.bone_lengths_m
            out = batch.filter_sequence(p, c, t, np.ascontiguousarray(lengths))
        else:
            out = batch.filter_sequence(p, c, t, None)
            lengths = np.tile(np.array(self._core.model.bone_lengths_m), (len(p), 1))
        # The recording is the performer's latest stream: the filter ends as after flush(),
        # knowing what the learner learned from it.
        self._core.reset()
        self._ended_trunk = out["trunk_references"]
        if learning is not None:
            self._learner = learner
            self._core.set_bone_lengths(learner.bone_lengths_m.tolist())
            self._core_lengths = None
        self._ended = True
        return Trajectory(out["positions_m"], out["joint_angles_rad"], out["flags"], out["timestamps_s"],
                          lengths, learning)

    def reset(self) -> None:
        """Forgets the stream, and what the learner learned from it; the config stays."""
        self._core.reset()
        self._ended = False
        if self._learner is not None:
            self._learner.reset()
            self._core.set_bone_lengths(self._learner.bone_lengths_m.tolist())
            self._core_lengths = None


def check_streaming_rate(config: Config) -> None:
    """ValueError unless ``config`` streams: update returns one pose per input frame."""
    if config.output_rate_hz > 0.0:
        raise ValueError(
            f"config.output_rate_hz = {config.output_rate_hz}: a requested output rate applies to "
            "filter_sequence; streaming update returns one pose per input frame (use output_rate_hz=0)"
        )


def _bone_array(bone_lengths) -> list:
    if isinstance(bone_lengths, Mapping):
        missing = [b for b in BONE_NAMES if b not in bone_lengths]
        unknown = sorted(set(bone_lengths) - set(BONE_NAMES))
        if missing or unknown:
            raise KeyError(
                f"bone_lengths: missing {missing}, unknown {unknown}; expected the keys {list(BONE_NAMES)}"
            )
        values = [bone_lengths[b] for b in BONE_NAMES]
    elif isinstance(bone_lengths, (str, bytes)) or not isinstance(bone_lengths, Sequence) and not isinstance(
            bone_lengths, np.ndarray):
        raise ValueError(f"bone_lengths: expected a mapping by bone name or a sequence of "
                         f"{len(BONE_NAMES)} lengths in metres, got {bone_lengths!r}")
    else:
        values = list(bone_lengths)
    if len(values) != len(BONE_NAMES):
        raise ValueError(f"bone_lengths: expected {len(BONE_NAMES)} lengths, got {len(values)}")
    lengths = []
    for name, value in zip(BONE_NAMES, values):
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ValueError(f"bone_lengths['{name}'] = {value!r}, expected a length in metres")
        lengths.append(float(value))
    low, high = _core.BodyModel.min_bone_length_m, _core.BodyModel.max_bone_length_m
    for name, value in zip(BONE_NAMES, lengths):
        if not low <= value <= high:
            raise ValueError(f"bone_lengths['{name}'] = {value!r}, expected metres in [{low}, {high}]")
    return lengths


def _pose(p) -> Pose:
    return Pose(p.positions_m, p.joint_angles_rad, p.flags, p.t_s)  # arrays the binding made for us


def _trajectory_from_poses(poses, joints: int) -> Trajectory:
    return Trajectory(
        np.array([p.positions_m for p in poses]).reshape(len(poses), joints, 3),
        np.array([p.joint_angles_rad for p in poses]).reshape(len(poses), len(JOINT_ANGLE_NAMES)),
        np.array([p.flags for p in poses], np.uint16).reshape(len(poses), joints),
        np.array([p.t_s for p in poses], np.float64),
    )
