"""Several tracked people in one stream: one :class:`kinfilter.Filter` (limb learner included) per
body id, made, kept and retired by the C++ core's ``BodyRoster`` (the rules of its ``MultiFilter``)."""

from __future__ import annotations

import dataclasses
import numbers
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from kinfilter import _core
from kinfilter.config import Config
from kinfilter.filter import Filter, Pose, Trajectory, _check_depth, _real_array, check_streaming_rate
from kinfilter.formats import Recording

_DEFAULTS = _core.MultiFilterConfig()


class MultiFilter:
    """Algorithm 1 and 2 for every person a tracker reports: a body id's Filter is made when the
    id first appears, kept while it is seen, and dropped once it has been unseen for
    ``retire_after_s`` seconds; an id seen again after a frame or more away whose torso root moved
    farther than ``restart_distance_m`` metres is another person and starts over. Each body's
    poses are exactly those of a Filter of its own fed that body's frames.

    Parameters
    ----------
    profile:
        Skeleton profile name, shared by every body.
    config:
        A :class:`kinfilter.config.Config`, a mapping of its fields, or None: every body's Filter
        takes it.
    retire_after_s, restart_distance_m:
        The bookkeeping's two settings (``kinfilter._core.MultiFilterConfig`` has their ranges).
    """

    def __init__(
        self,
        profile: str,
        config: Union[Config, Mapping, None] = None,
        *,
        retire_after_s: float = _DEFAULTS.retire_after_s,
        restart_distance_m: float = _DEFAULTS.restart_distance_m,
    ) -> None:
        first = Filter(profile, config)  # checks the profile and the config, naming them
        self.config = first.config
        self.profile = first.profile
        self._profile_name = profile
        self._roster = _core.BodyRoster(
            self.profile, _core.MultiFilterConfig(retire_after_s=_number(retire_after_s, "retire_after_s"),
                                                  restart_distance_m=_number(restart_distance_m, "restart_distance_m")),
            self.config.confidence_threshold)
        self._filters: Dict[int, Filter] = {}

    @property
    def ids(self) -> Tuple[int, ...]:
        """The live body ids, ascending."""
        return tuple(self._roster.ids)

    def __len__(self) -> int:
        """The number of live filters."""
        return len(self._filters)

    def filter(self, body_id: int) -> Filter:
        """The Filter of a live body; KeyError naming the id otherwise."""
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
        retired, started = self._roster.observe(frame, t)
        out: Dict[int, List[Pose]] = {}
        for body_id in retired + started:  # a filter that goes gives up what its delay held back
            if body_id in self._filters:
                _add(out, body_id, _poses(self._filters.pop(body_id).flush()))
        for body_id in started:
            self._filters[body_id] = Filter(self._profile_name, self.config)
        for body_id, positions, confidence in frame:
            pose = self._filters[body_id].update(positions, confidence, t, depth)
            if pose is not None:
                _add(out, body_id, [pose])
        return out

    def flush(self) -> Dict[int, Trajectory]:
        """The poses still held back by each live filter's delay, by body id; the stream ends and
        every body is forgotten."""
        out = {body_id: f.flush() for body_id, f in self._filters.items()}
        self._filters.clear()
        self._roster = _core.BodyRoster(self.profile, self._roster.config, self.config.confidence_threshold)
        return out

    def filter_sequence(self, frames: Sequence[Sequence[tuple]], timestamps) -> Dict[int, Trajectory]:
        """Filters a whole multi-body recording from a fresh state (a stream in progress is kept
        apart): ``frames[k]`` the bodies of the frame at ``timestamps[k]`` seconds, as
        :meth:`update` takes them. Returns ``{body_id: Trajectory}``: per id exactly the poses
        that :meth:`update` over the recording and then :meth:`flush` give it, at
        ``config.output_rate_hz`` if set. The core's roster splits the recording into each body's
        runs under one filter (``_core.BodyRoster.spans``); each run goes through a fresh
        :meth:`Filter.filter_sequence`, and an id's runs are joined in time order (``bone_lengths``
        joined too; ``learning`` None). ValueError naming the argument (``frames[k]: bodies[b]...``,
        ``timestamps[k]``)."""
        if isinstance(frames, (str, bytes)) or not isinstance(frames, Sequence):
            raise ValueError(f"frames: expected a sequence of frames of bodies, got {type(frames).__name__}")
        checked = [_bodies(bodies, f"frames[{k}]: ") for k, bodies in enumerate(frames)]
        t = _real_array(timestamps, "timestamps")
        if t.ndim != 1:
            raise ValueError(f"timestamps: expected shape ({len(checked)},), got {t.shape}")
        runs: Dict[int, List[Trajectory]] = {}
        joints = self.profile.joint_count
        for body_id, indices, slots in self._roster.spans(checked, t):
            bodies = [checked[k][s] for k, s in zip(indices, slots)]
            positions = np.stack([p for _, p, _ in bodies])
            confidence = np.stack([np.ones(joints) if c is None else c for _, _, c in bodies])
            run = Filter(self._profile_name, self.config).filter_sequence(positions, confidence, t[indices])
            runs.setdefault(body_id, []).append(run)
        return {body_id: _joined(parts) for body_id, parts in runs.items()}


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
    return Trajectory(*(np.concatenate([getattr(p, field) for p in parts])
                        for field in ("positions_m", "joint_angles_rad", "flags", "timestamps_s", "bone_lengths_m")))


__all__ = ["MultiFilter", "interleave"]
