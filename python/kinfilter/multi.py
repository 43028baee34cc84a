"""Several tracked people in one stream: one :class:`kinfilter.Filter` (limb learner included) per
body id, made, kept and retired by the C++ core's ``BodyRoster`` (the rules of its ``MultiFilter``)."""

from __future__ import annotations

import collections
import dataclasses
import numbers
from typing import Deque, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from kinfilter import _core
from kinfilter.config import Config
from kinfilter.filter import Filter, Pose, Trajectory, _check_depth, _real_array, check_streaming_rate
from kinfilter.formats import Recording
from kinfilter.learner import LimbLearner

_DEFAULTS = _core.MultiFilterConfig()


class MultiFilter:
    """Algorithm 1 and 2 for every person a tracker reports: a performer's Filter is made when
    its first id appears, kept while it is seen, and dropped once it has been unseen for
    ``retire_after_s`` seconds; an id seen again after a frame or more away whose torso root moved
    farther than ``restart_distance_m`` metres is another person and starts over. A new id takes
    over a performer lost at most ``takeover_window_s`` ago, its filter and learned bones
    included, when its torso root is within ``takeover_distance_m`` of where the lost one was
    heading, the RMS of its observed bone lengths minus the learned ones is at most
    ``takeover_bone_tolerance_m``, and no other pair is as good (``_core.BodyRoster`` has the
    rule). Output is keyed by each performer's first id; ``Pose.tracker_id`` is the id the
    tracker gave. Each performer's poses are exactly those of a Filter of its own fed its frames.

    Parameters
    ----------
    profile:
        Skeleton profile name, shared by every body.
    config:
        A :class:`kinfilter.config.Config`, a mapping of its fields, or None: every body's Filter
        takes it.
    retire_after_s, restart_distance_m, takeover_window_s, takeover_distance_m, takeover_bone_tolerance_m:
        The bookkeeping's settings (``kinfilter._core.MultiFilterConfig`` has their units and ranges).
    """

    def __init__(
        self,
        profile: str,
        config: Union[Config, Mapping, None] = None,
        *,
        retire_after_s: float = _DEFAULTS.retire_after_s,
        restart_distance_m: float = _DEFAULTS.restart_distance_m,
        takeover_window_s: float = _DEFAULTS.takeover_window_s,
        takeover_distance_m: float = _DEFAULTS.takeover_distance_m,
        takeover_bone_tolerance_m: float = _DEFAULTS.takeover_bone_tolerance_m,
    ) -> None:
        first = Filter(profile, config)  # checks the profile and the config, naming them
        self.config = first.config
        self.profile = first.profile
        self._profile_name = profile
        settings = {"retire_after_s": retire_after_s, "restart_distance_m": restart_distance_m,
                    "takeover_window_s": takeover_window_s, "takeover_distance_m": takeover_distance_m,
                    "takeover_bone_tolerance_m": takeover_bone_tolerance_m}
        self._roster = _core.BodyRoster(
            self.profile, _core.MultiFilterConfig(**{k: _number(v, k) for k, v in settings.items()}),
            self.config.confidence_threshold)
        self._filters: Dict[int, Filter] = {}
        # Per performer, (t_s, tracker id) of the frames its filter has not released a pose of yet.
        self._pending: Dict[int, Deque[Tuple[float, int]]] = {}

    @property
    def ids(self) -> Tuple[int, ...]:
        """The live performers' ids (each one's first), ascending."""
        return tuple(self._roster.ids)

    def __len__(self) -> int:
        """The number of live filters."""
        return len(self._filters)

    def filter(self, body_id: int) -> Filter:
        """The Filter of a live performer (by its first id); KeyError naming the id otherwise."""
        if body_id not in self._filters:
            raise KeyError(f"body_id: {body_id!r} has no live filter; live ids: {list(self.ids)}")
        return self._filters[body_id]

    def update(self, bodies: Sequence[tuple], t_s: float,
               depth: Optional[_core.DepthImage] = None) -> Dict[int, List[Pose]]:
        """Filters one tracker frame: ``bodies`` a sequence of ``(body_id, positions (J, 3) m,
        confidence (J,) in [0, 1] or None)`` tuples (or lists), ``t_s`` its time in seconds, after the previous
        frame's; ``depth`` the ``kinfilter.DepthImage`` that came with it, which every body's
        filter checks its observation against (``Filter.update``), or None. Returns
        ``{body_id: [Pose, ...]}``, oldest first, for the bodies whose filter
        released poses: this frame's one once the interpolation's delay has filled (each behind
        by that delay, as :meth:`Filter.update`), and before it, for a body retired or restarted
        by this frame, the poses its old filter still held back (flushed). The whole frame is
        checked before anything changes: ValueError naming the argument, and the state is as it was."""
        if isinstance(t_s, bool) or not isinstance(t_s, numbers.Real):
            raise ValueError(f"t_s: expected a number of seconds, got {type(t_s).__name__}")
        _check_depth(depth)
        check_streaming_rate(self.config)  # before the roster changes: each body's Filter.update would refuse
        frame = _bodies(bodies, "")
        t = float(t_s)
        retired, started, performers = self._roster.observe(frame, t)
        out: Dict[int, List[Pose]] = {}
        for key in retired + started:  # a filter that goes gives up what its delay held back
            if key in self._filters:
                _add(out, key, self._tagged(key, _poses(self._filters.pop(key).flush())))
                del self._pending[key]
        for key in started:
            self._filters[key] = Filter(self._profile_name, self.config)
            self._pending[key] = collections.deque()
        for key, (tracker_id, positions, confidence) in zip(performers, frame):
            f = self._filters[key]
            self._pending[key].append((t, tracker_id))
            pose = f.update(positions, confidence, t, depth)
            # What a new id must match to take this performer over, should it be lost.
            self._roster.set_bone_lengths(key, list(f.bone_lengths_m.values()))
            if pose is not None:
                _add(out, key, self._tagged(key, [pose]))
        return out

    def _tagged(self, key: int, poses: List[Pose]) -> List[Pose]:
        """The poses with the tracker id of the frame each is of (a pose is of an input frame,
        at its time, released behind it by the spline's delay)."""
        pending = self._pending[key]
        out = []
        for pose in poses:
            while pending[0][0] < pose.t_s:
                pending.popleft()
            out.append(dataclasses.replace(pose, tracker_id=pending[0][1]))
        return out

    def flush(self) -> Dict[int, Trajectory]:
        """The poses still held back by each live filter's delay, by body id; the stream ends and
        every body is forgotten."""
        out = {}
        for key, f in self._filters.items():
            held = f.flush()
            ids = [p.tracker_id for p in self._tagged(key, _poses(held))]
            out[key] = dataclasses.replace(held, tracker_ids=np.array(ids, np.int64))
        self._filters.clear()
        self._pending.clear()
        self._roster = _core.BodyRoster(self.profile, self._roster.config, self.config.confidence_threshold)
        return out

    def filter_sequence(self, frames: Sequence[Sequence[tuple]], timestamps) -> Dict[int, Trajectory]:
        """Filters a whole multi-body recording from a fresh state (a stream in progress is kept
        apart): ``frames[k]`` the bodies of the frame at ``timestamps[k]`` seconds, as
        :meth:`update` takes them. Returns ``{body_id: Trajectory}``: per id exactly the poses
        that :meth:`update` over the recording and then :meth:`flush` give it, at
        ``config.output_rate_hz`` if set. The core's roster splits the recording into each
        performer's runs under one filter (``_core.BodyRoster.spans``, with each performer's lengths
        as its Filter's learner learns them, for the take-over test); each run goes through a fresh
        :meth:`Filter.filter_sequence`, and a performer's runs are joined in time order
        (``bone_lengths`` and ``tracker_ids`` joined too; ``learning`` None). ValueError naming the argument (``frames[k]: bodies[b]...``,
        ``timestamps[k]``)."""
        if isinstance(frames, (str, bytes)) or not isinstance(frames, Sequence):
            raise ValueError(f"frames: expected a sequence of frames of bodies, got {type(frames).__name__}")
        checked = [_bodies(bodies, f"frames[{k}]: ") for k, bodies in enumerate(frames)]
        t = _real_array(timestamps, "timestamps")
        if t.ndim != 1:
            raise ValueError(f"timestamps: expected shape ({len(checked)},), got {t.shape}")
        runs: Dict[int, List[Trajectory]] = {}
        joints = self.profile.joint_count
        learners: Dict[int, LimbLearner] = {}

        def learn(performer: int, started: bool, k: int, slot: int) -> list:
            # The lengths a streaming Filter's learner holds after this frame (the same learner
            # as a fresh Filter's: its settings, no given lengths, no floor).
            if started:
                learners[performer] = LimbLearner(self.profile, self.config)
            _, positions, confidence = checked[k][slot]
            return learners[performer].update(positions, np.ones(joints) if confidence is None else confidence).tolist()

        for key, indices, slots in self._roster.spans(checked, t, learn):
            bodies = [checked[k][s] for k, s in zip(indices, slots)]
            positions = np.stack([p for _, p, _ in bodies])
            confidence = np.stack([np.ones(joints) if c is None else c for _, _, c in bodies])
            run = Filter(self._profile_name, self.config).filter_sequence(positions, confidence, t[indices])
            # Each pose's tracker id: that of the latest input frame at or before it.
            ids = np.array([tracker_id for tracker_id, _, _ in bodies], np.int64)
            at = np.searchsorted(t[indices], run.timestamps_s, side="right") - 1
            runs.setdefault(key, []).append(dataclasses.replace(run, tracker_ids=ids[at]))
        return {key: _joined(parts) for key, parts in runs.items()}


def interleave(recordings: Mapping[int, Recording]) -> Tuple[List[List[tuple]], np.ndarray]:
    """One tracker stream of several bodies' recordings (``kinfilter.formats.read_bodies``):
    ``(frames, timestamps)`` as :meth:`MultiFilter.filter_sequence` takes them, the timestamps
    any body has, ascending, and at each the ``(body_id, positions, confidence)`` of the bodies
    seen then, in id order."""
    timestamps = np.unique(np.concatenate([r.timestamps_s for r in recordings.values()]))
    frames: List[List[tuple]] = [[] for _ in timestamps]
    for body_id in sorted(recordings):
        r = recordings[body_id]
        for k, row in enumerate(np.searchsorted(timestamps, r.timestamps_s)):
            frames[row].append((body_id, r.positions_m[k], r.confidence[k]))
    return frames, timestamps


def _bodies(bodies, where: str) -> List[tuple]:
    """A frame's bodies as the core takes them, the arrays float64 (their shapes and values are
    the core's to judge); ValueError naming ``where`` + ``bodies[i]...``."""
    if isinstance(bodies, (str, bytes)) or not isinstance(bodies, Sequence):
        raise ValueError(f"{where}bodies: expected a sequence of (body_id, positions, confidence), "
                         f"got {type(bodies).__name__}")
    frame = []
    for index, body in enumerate(bodies):
        name = f"{where}bodies[{index}]"
        if not isinstance(body, (tuple, list)) or len(body) != 3:
            raise ValueError(f"{name}: expected a tuple (body_id, positions, confidence), got {body!r}")
        body_id, positions, confidence = body
        frame.append((body_id, _real_array(positions, f"{name}.positions"),
                      None if confidence is None else _real_array(confidence, f"{name}.confidence")))
    return frame


def _number(value, name: str) -> float:
    """A setting as the core's config takes it, which judges its range (NaN and inf included);
    ValueError naming it for what pybind11 would refuse with a TypeError."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:  # an int beyond any float, 10**400
        raise ValueError(f"{name} = {value!r}, expected a number within a double's range") from None


def _add(out: Dict[int, List[Pose]], body_id: int, poses: List[Pose]) -> None:
    if poses:
        out.setdefault(body_id, []).extend(poses)


def _poses(trajectory: Trajectory) -> List[Pose]:
    return [Pose(trajectory.positions_m[k], trajectory.joint_angles_rad[k], trajectory.flags[k],
                 float(trajectory.timestamps_s[k])) for k in range(len(trajectory.timestamps_s))]


def _joined(parts: List[Trajectory]) -> Trajectory:
    """One id's runs, one after the other in time."""
    if len(parts) == 1:
        return dataclasses.replace(parts[0], learning=None)
    joined = {field: np.concatenate([getattr(p, field) for p in parts])
              for field in ("positions_m", "joint_angles_rad", "flags", "timestamps_s", "bone_lengths_m", "tracker_ids")}
    return Trajectory(**joined)


__all__ = ["MultiFilter", "interleave"]
