"""Learning the performer's bone lengths: Algorithm 2 and Eq. (3) of Sec. 4.

Per bone, the learner averages the lengths it observes (both end joints confident) over the first
N such frames, Eq. (3), and then freezes ("learning" and "fixation"). A bone whose observed
length departs from the frozen one by more than MaxDist for M consecutive observed frames is
learned again (its k reset, Algorithm 2, line 3), the new average starting with those M frames;
M guards against a few bad frames (an object in the hand) resetting a good length. Before a bone
has been observed its length is Contini's for the height H estimated so far
(``kinfilter.anthropometry``), or the initial length given.

The learner reads only the input. One implementation serves a frame (``update``) and a whole
recording (``learn``, ``sequence``): the observed lengths (``_core.observed_bone_lengths``, in
C++: a stream's learner measures them every frame) and height estimates are measured over a
block of frames at once, and the running averages advance frame by frame, so any split of a
stream into blocks gives the same numbers bit for bit.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Optional, Sequence, Union

import numpy as np

from kinfilter import _core
from kinfilter.anthropometry import HeightEstimate, as_floor_plane, bone_ratios
from kinfilter.config import Config

BONE_NAMES: tuple = tuple(_core.bone_names())
# Blocks longer than this look ahead with NumPy past frames that cannot change a frozen bone;
# shorter ones (a stream's single frames) are cheaper through the plain loop.
_SKIP_AHEAD_FRAMES = 8
# Each bone's partner on the other side (upper_arm_left <-> upper_arm_right, ...).
_PARTNER = np.array([BONE_NAMES.index(n.rsplit("_", 1)[0] + ("_right" if n.endswith("_left") else "_left"))
                     for n in BONE_NAMES], np.intp)


@dataclasses.dataclass(frozen=True)
class LearnedSequence:
    """The learner's pass over a recording.

    bone_lengths_m: (T, 8) the model's length of each bone at each input frame, metres.
    observed_lengths_m: (T, 8) the instantaneous lengths the learner used, NaN where discarded.
    learned: (T, 8) True where the bone's length comes from observations (else from the prior).
    relearned: (frame, bone name) of every re-learning (Algorithm 2, line 3), in frame order.
    heights_m: (T,) the height estimate H after each frame, metres.
    height: the height estimate after the last frame, with its source.
    """

    bone_lengths_m: np.ndarray
    observed_lengths_m: np.ndarray
    learned: np.ndarray
    relearned: tuple
    heights_m: np.ndarray
    height: HeightEstimate


class LimbLearner:
    """Algorithm 2 over one stream of frames of a skeleton profile.

    Parameters
    ----------
    profile:
        A ``_core.SkeletonProfile``.
    config:
        The filter's :class:`Config` (``learn_frames``, ``relearn_distance_m``,
        ``relearn_persist_frames``, ``symmetric_lengths``, ``learn_confidence_threshold``,
        ``height_m``).
    initial_lengths_m:
        (8,) lengths before a bone is observed; None for Contini's of the estimated height.
    floor_plane:
        (a, b, c, d) of the floor, a x + b y + c z + d = 0 in the input frame, or None.
    """

    def __init__(self, profile, config: Config, initial_lengths_m: Optional[Sequence[float]] = None,
                 floor_plane=None) -> None:
        self.profile = profile
        self.config = config
        self.floor_plane = as_floor_plane(floor_plane)
        self.initial_lengths_m = None if initial_lengths_m is None else np.array(initial_lengths_m, np.float64)
        self._ratios = bone_ratios()
        self._floor_source = "floor_plane" if self.floor_plane is not None else "estimated_floor"
        self.reset()

    def fresh(self) -> "LimbLearner":
        """A learner with the same settings that has learned nothing yet (it shares the
        settings, which nothing changes, and has a state of its own)."""
        learner = copy.copy(self)
        learner.reset()
        return learner

    def reset(self) -> None:
        """Forgets everything learned: the next frame starts afresh."""
        bones = len(BONE_NAMES)
        # Per bone, plain Python numbers: the recurrence reads them one at a time (see _learn).
        self._count = [0] * bones  # k of Eq. (3)
        self._total = [0.0] * bones
        self._mean = [0.0] * bones
        self._run = [0] * bones  # consecutive departures beyond MaxDist
        self._run_total = [0.0] * bones  # and the sum of their lengths
        self._height_sums = _core.HeightSums()
        self._frame = 0
        self._relearned: list = []
        self._lengths = self._output(np.zeros(bones), np.zeros(bones, bool), self._height()[0])

    @property
    def bone_lengths_m(self) -> np.ndarray:
        """(8,) the current lengths, metres."""
        return self._lengths.copy()

    @property
    def height(self) -> HeightEstimate:
        """The height estimate so far."""
        height, source = self._height()
        s = self._height_sums
        counts = {self._floor_source: s.floor_frames, "segments": s.segments_frames, "default": 0}
        return HeightEstimate(float(height), source, int(counts[source]))

    @property
    def relearned(self) -> tuple:
        """(frame, bone name) of every re-learning so far."""
        return tuple(self._relearned)

    def update(self, positions: np.ndarray, confidence: np.ndarray) -> np.ndarray:
        """Learns from one frame, (J, 3) m and (J,) confidence; returns the (8,) lengths the model
        takes for this frame, read-only (the same array while they stay the same). The arrays
        must already have those shapes."""
        return self._advance(positions[None], confidence[None], record=False)

    def update_observed(self, observed_m: np.ndarray, positions: np.ndarray, confidence: np.ndarray) -> np.ndarray:
        """As ``update``, with the frame's ``_core.observed_bone_lengths`` (1, 8) m already
        measured (the core's update measures them when it runs the learner's stage)."""
        return self._advance(positions[None], confidence[None], record=False, observed=observed_m)

    def learn(self, positions: np.ndarray, confidence: np.ndarray) -> LearnedSequence:
        """Learns from frames (T, J, 3) m and (T, J) confidence, continuing from the state so far,
        exactly as ``update`` would frame by frame; returns what each frame gave."""
        return self._advance(positions, confidence, record=True)

    def sequence(self, positions: np.ndarray, confidence: np.ndarray) -> LearnedSequence:
        """One causal pass over a recording from a fresh state: (T, J, 3) m and (T, J)
        confidence. This learner's state is neither used nor changed."""
        return self.fresh().learn(positions, confidence)

    def _advance(self, positions: np.ndarray, confidence: np.ndarray, record: bool,
                 observed: Optional[np.ndarray] = None):
        """Algorithm 2 over a block of T frames, the one implementation behind ``update`` (T = 1)
        and ``learn``: the block's observed lengths are measured at once, each bone's running
        average and fixation advance frame by frame (_learn), and the lengths combine the
        averages with the prior. Returns the lengths after the last frame, or with ``record``
        the block's LearnedSequence. ``observed``: the block's observed lengths, if measured
        already."""
        cfg = self.config
        if observed is None:
            observed = _core.observed_bone_lengths(self.profile, positions, confidence, cfg.learn_confidence_threshold)
        frames, first = len(observed), self._frame
        if record:  # the state before the block, which its first frames' records start from
            start = (self._mean[:], self._count[:], self._height()[0])
        snapshots = [] if record else None
        changed = self._learn(observed, first, snapshots)
        self._frame += frames
        init = min(frames, max(0, cfg.learn_frames - first))  # H is estimated in the initialisation phase (Sec. 4)
        if init:  # H after each of the block's initialisation frames
            init_heights = _core.add_height_estimates(
                self._height_sums, self.profile, positions[:init], confidence[:init],
                cfg.learn_confidence_threshold, observed[:init], self.floor_plane, cfg.height_m)
        # The prior blends in from the first frame on (no length steps when the initialisation
        # phase ends and H stops moving), and stands for the bones not observed yet.
        blend = cfg.length_prior_weight > 0.0
        if not record:
            if not changed and not (init and (blend or self._prior_in_use())):
                return self._lengths  # frozen bones, and H as before: the same lengths
            mean = np.array(self._mean)
            if blend or 0 in self._count:
                self._lengths = self._output(mean, np.array(self._count) > 0, self._height()[0])
            else:  # every bone observed and no blend: the prior is not read
                self._lengths = self._output(mean, None, None)
            return self._lengths

        heights = np.full(frames, start[2])
        if init:
            heights[:init] = init_heights
            heights[init:] = init_heights[-1]
        # Each frame's averages: the block's start, or the latest frame that changed them.
        at = np.searchsorted([t for t, _, _ in snapshots], np.arange(frames), side="right")
        means = np.array([start[0]] + [m for _, m, _ in snapshots])[at]
        seen = np.array([start[1]] + [c for _, _, c in snapshots])[at] > 0
        lengths = self._output(means, seen, heights[:, None])
        if frames:
            self._lengths = lengths[-1]
        relearned = tuple(event for event in self._relearned if event[0] >= first)
        learned = seen | seen[:, _PARTNER] if cfg.symmetric_lengths else seen
        return LearnedSequence(lengths, observed, learned, relearned, heights, self.height)

    def _learn(self, observed: np.ndarray, first: int, snapshots: Optional[list]) -> bool:
        """Eq. (3) and fixation over a block's observed lengths ((T, 8), NaN where not
        observed), frame by frame: a bone's state depends on its previous observation, so this
        is a recurrence. Returns whether any average changed; appends to ``snapshots`` (if
        given) (frame, means, counts) after each frame that changed one."""
        learn_frames, distance_m = self.config.learn_frames, self.config.relearn_distance_m
        persist_frames = self.config.relearn_persist_frames
        count, total, mean = self._count, self._total, self._mean
        run, run_total = self._run, self._run_total
        changed_any = False
        rows = observed.tolist()  # plain floats: the recurrence reads them one at a time
        frames, t = len(rows), 0
        while t < frames:
            if frames - t > _SKIP_AHEAD_FRAMES and not any(run) and min(count) >= learn_frames:
                # Every bone frozen and no departure under way: a frame within MaxDist of the
                # frozen lengths changes nothing, so the recurrence resumes at the next frame
                # that departs (a recording's frames after the initialisation phase at once).
                rest = observed[t:]
                departs = ~(np.abs(rest - np.array(mean)) <= distance_m) & ~np.isnan(rest)
                ahead = np.flatnonzero(departs.any(axis=1))
                if not ahead.size:
                    break
                t += int(ahead[0])
            row = rows[t]
            changed = False
            for b, length in enumerate(row):
                if length != length:  # NaN: not observed in this frame
                    continue
                if count[b] < learn_frames:  # learning: Eq. (3), the mean of the first k samples
                    count[b] += 1
                    total[b] += length
                    mean[b] = total[b] / count[b]
                    changed = True
                    continue
                # Fixation: a persistent departure beyond MaxDist re-learns the bone (Algorithm
                # 2, line 3), its learning phase starting with the departed samples themselves.
                # (The chained comparison is |length - mean| <= MaxDist without a call to abs.)
                if not -distance_m <= length - mean[b] <= distance_m:
                    run[b] += 1
                    run_total[b] += length
                    if run[b] >= persist_frames:
                        count[b], total[b] = run[b], run_total[b]
                        mean[b] = total[b] / count[b]
                        run[b], run_total[b] = 0, 0.0
                        self._relearned.append((first + t, BONE_NAMES[b]))
                        changed = True
                elif run[b]:
                    run[b], run_total[b] = 0, 0.0
            if changed:
                changed_any = True
                if snapshots is not None:
                    snapshots.append((t, mean[:], count[:]))
            t += 1
        return changed_any

    def _prior_in_use(self) -> bool:
        """True while some bone takes the prior: neither it nor, with symmetric lengths, its
        partner observed yet."""
        count = self._count
        if 0 not in count:  # every bone observed (most frames of a stream): no pairs to look at
            return False
        return not self.config.symmetric_lengths or any(
            count[b] == 0 and count[partner] == 0 for b, partner in enumerate(_PARTNER.tolist()))

    def _height(self) -> tuple:
        """H from the sums so far, and its source."""
        s = self._height_sums
        source = s.source
        name = (self._floor_source if source == _core.HeightSource.floor else
                "segments" if source == _core.HeightSource.segments else "default")
        return s.height_m(self.config.height_m), name

    def _prior(self, height_m) -> np.ndarray:
        """Lengths of unobserved bones for a height (scalar, or (T, 1) giving (T, 8))."""
        if self.initial_lengths_m is not None:
            return np.broadcast_to(self.initial_lengths_m, np.shape(height_m)[:-1] + (len(BONE_NAMES),))
        return self._ratios * height_m

    def _output(self, mean: np.ndarray, seen: Optional[np.ndarray], height_m) -> np.ndarray:
        """The lengths (read-only: the filter keeps them by identity) from the means, where each
        bone was seen (None: all of them, and neither H nor the prior is read), and H."""
        prior = None if seen is None else self._prior(height_m)
        lengths = _combine(mean, seen, prior, self.config.symmetric_lengths)
        weight = self.config.length_prior_weight
        if weight > 0.0 and prior is not None:
            # The posterior mean of two estimates of the performer's bone: the tracker's own
            # length (short where the tracker places its joints inside the limb) and the
            # prior, which with Contini's ratios predicts each bone from the body's size
            # measured on all of them. A bone taking the prior alone stays the prior.
            lengths = (1.0 - weight) * lengths + weight * prior
        lengths.flags.writeable = False
        return lengths


def _combine(mean, seen, prior, symmetric: bool) -> np.ndarray:
    """Each bone's length: its learned mean once seen, else the prior; with ``symmetric``, the
    mean of the two sides where both are seen, and the seen side's where one is. ``seen`` None:
    every bone is seen, and ``prior`` is not read."""
    if symmetric:
        partner_mean = mean[..., _PARTNER]
        both = 0.5 * (mean + partner_mean)
        if seen is None:
            return both
        partner_seen = seen[..., _PARTNER]
        own = np.where(seen, mean, prior)
        return np.where(seen & partner_seen, both, np.where(partner_seen & ~seen, partner_mean, own))
    return mean if seen is None else np.where(seen, mean, prior)


def estimate_height(
    positions,
    confidence=None,
    profile: Union[str, object] = "kinect_v2",
    floor_plane: Optional[Sequence[float]] = None,
    config: Optional[Config] = None,
) -> HeightEstimate:
    """The performer's standing height from a recording, as the learner estimates it (over the
    first ``config.learn_frames`` frames, from joints at least ``config.learn_confidence_threshold``
    confident): ``positions`` (T, J, 3) m, ``confidence`` (T, J) or None for all tracked, the
    profile or its name, and an optional ``floor_plane`` (a, b, c, d)."""
    prof = _core.profile(profile) if isinstance(profile, str) else profile
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 3 or p.shape[1:] != (prof.joint_count, 3):
        raise ValueError(f"positions: expected shape (T, {prof.joint_count}, 3), got {p.shape}")
    c = np.ones(p.shape[:2]) if confidence is None else np.asarray(confidence, dtype=np.float64)
    if c.shape != p.shape[:2]:
        raise ValueError(f"confidence: expected shape {p.shape[:2]}, got {c.shape}")
    return LimbLearner(prof, config or Config(), floor_plane=floor_plane).sequence(p, c).height
