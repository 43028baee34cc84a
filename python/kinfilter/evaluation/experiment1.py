"""Experiment 1 (Sec. 5.1): instantaneous position errors against a marker-based reference.

Every stream (raw tracker, kinfilter with fixed or learned lengths, the peers) is moved by the
same rigid transform and the same time shift, both estimated once on the raw stream, resampled
to the reference clock by cubic splines, and compared joint by joint with the SCoRE joint
centres: mean and SD of the Euclidean error (Table 1), bone lengths and their errors (Table 3),
the right forearm over time (Fig. 6), jitter and added lag.
"""

from __future__ import annotations

import dataclasses
from typing import Callable, Dict, List, Optional

import numpy as np

from kinfilter import _core
from kinfilter.config import Config
from kinfilter.evaluation import ablation
from kinfilter.evaluation import alignment as alignment_module
from kinfilter.evaluation.metrics import (ARM_BONES, ARM_JOINTS, AlignmentMetrics, BoneLength, ComparedJoint,
                                          Experiment1Metrics, FrameCounts, JointError, OtherAlignment)
from kinfilter.evaluation.score import GroundTruth, ground_truth
from kinfilter.evaluation.streams import Stream, all_streams, kinfilter_stream
from kinfilter.formats import Recording

# Biomechanical practice low-passes marker data before differentiating it (Winter, Biomechanics
# and Motor Control of Human Movement): 6 Hz keeps arm motion and drops marker noise.
GROUND_TRUTH_ACCELERATION_CUTOFF_HZ = 6.0
# Candidate shifts of a stream against the raw one when measuring its added lag.
LAG_SEARCH_S = (-0.2, 0.4, 0.005)
# Past these the trial's figures say more about the tracker losing the performer, or about a cut
# reference, than about any filter: the report warns.
MAX_ALIGNMENT_RESIDUAL_M = 0.10
MIN_REFERENCE_COVERAGE = 0.9


def bone_joints(profile_name: str) -> Dict[str, tuple]:
    """bone name -> (proximal joint, distal joint) names of a profile."""
    profile = _core.profile(profile_name)
    names = profile.joint_names
    return {bone: (names[a], names[b]) for bone, (a, b) in zip(_core.bone_names(), profile.modelled_bones)}


def error_table(positions, joint_names, truth: Dict[str, np.ndarray]) -> Dict[str, ComparedJoint]:
    """Table 1: per joint of ``truth`` (name -> (N, 3) m), the mean and SD in cm of the distance
    from the stream's positions (N, J, 3) over the frames where both are present."""
    names = list(joint_names)
    table = {}
    for joint, reference in truth.items():
        difference = np.asarray(positions)[:, names.index(joint)] - reference
        difference = difference[np.isfinite(difference).all(axis=1)]
        if len(difference) == 0:
            raise ValueError(f"positions: no frame where both the stream and the truth have {joint}")
        gap = np.linalg.norm(difference, axis=1)
        # The tracker's joints sit at a roughly constant offset from the anatomical centres; the
        # error left once each joint's mean offset is taken away is what a filter can act on.
        varying = np.linalg.norm(difference - difference.mean(axis=0), axis=1)
        table[joint] = ComparedJoint(JointError(float(gap.mean() * 100), float(gap.std() * 100)), int(gap.size),
                                     float(varying.mean() * 100))
    return table


def _warnings(residual_m: float, tracker_t_s, reference_t_s) -> List[str]:
    out = []
    if residual_m > MAX_ALIGNMENT_RESIDUAL_M:
        out.append(f"the rigid fit of tracker to reference leaves {residual_m * 1e3:.0f} mm "
                   f"(over {MAX_ALIGNMENT_RESIDUAL_M * 1e3:.0f} mm): the tracker lost the performer in part of "
                   "the trial, and its errors measure that as much as any filter")
    tracker_s = float(tracker_t_s[-1] - tracker_t_s[0])
    reference_s = float(reference_t_s[-1] - reference_t_s[0])
    if reference_s < MIN_REFERENCE_COVERAGE * tracker_s:
        out.append(f"the reference covers {reference_s:.2f} s of the tracker's {tracker_s:.2f} s")
    return out


def lengths(positions, joint_names, pair) -> np.ndarray:
    a, b = joint_names.index(pair[0]), joint_names.index(pair[1])
    return np.linalg.norm(positions[:, b] - positions[:, a], axis=1)


def low_pass(timestamps, series, cutoff_hz):
    """Zero-phase Butterworth low-pass of ``series`` (T, J, 3) along time, each joint over the
    frames where it is present (NaN elsewhere, and for a joint with too few frames to filter)."""
    from scipy.signal import butter, filtfilt

    rate_hz = 1.0 / float(np.median(np.diff(timestamps)))
    b, a = butter(2, cutoff_hz / (0.5 * rate_hz))
    out = np.full_like(series, np.nan)
    for j in range(series.shape[1]):
        ok = np.isfinite(series[:, j]).all(axis=-1)
        if np.count_nonzero(ok) > 3 * max(len(a), len(b)):
            out[ok, j] = filtfilt(b, a, series[ok, j], axis=0)
    return out


def _acceleration(timestamps, series):
    period = float(np.median(np.diff(timestamps)))
    acceleration = np.full_like(series, np.nan)
    acceleration[1:-1] = (series[2:] - 2 * series[1:-1] + series[:-2]) / period ** 2
    return acceleration


def truth_lengths_stream(tracker: Recording, truth: GroundTruth, defaults: Stream, overrides: dict,
                         description: str) -> Stream:
    """The defaults (changed by ``overrides``) on ``tracker`` with the arm bones fixed at the
    ground truth's mean lengths (each arm bone whose two joint centres the truth has) and every
    other bone at ``defaults``' final learned length: a reference of ``ablation.TRUTH_LENGTHS``."""
    lengths = np.array(defaults.bone_lengths_m[-1], np.float64)
    for b, (bone, (a, c)) in enumerate(bone_joints(tracker.profile).items()):
        if bone in ARM_BONES and a in truth.joints and c in truth.joints:
            lengths[b] = float(np.nanmean(np.linalg.norm(truth.joints[c] - truth.joints[a], axis=1)))
    stream = kinfilter_stream(tracker, False, None, overrides, bone_lengths=lengths.tolist())
    return dataclasses.replace(stream, description=description)


@dataclasses.dataclass(frozen=True)
class Experiment1:
    """The results of one paired trial: ``metrics`` the figures, the rest feeds the plots."""

    metrics: Experiment1Metrics
    alignment: alignment_module.Alignment
    truth: GroundTruth
    streams: Dict[str, Stream]
    aligned: Dict[str, np.ndarray]
    tracker_timestamps: np.ndarray
    joint_names: tuple


def run(
    tracker: Recording,
    targets: Recording,
    streams: Optional[Dict[str, Stream]] = None,
    alignment_method: str = "fit",
    progress: Callable[[str], None] = lambda message: None,
) -> Experiment1:
    """Experiment 1 on one trial: a tracker recording and its reference target recording."""
    if tracker.profile is None:
        raise ValueError("tracker: expected a tracker recording with a skeleton profile, got profile None")
    progress("ground truth: SCoRE joint centres")
    truth = ground_truth(targets)
    if streams is None:
        streams = all_streams(tracker, progress)
        for name, description, overrides in ablation.TRUTH_LENGTHS:
            progress(f"filtering: {name}")
            streams[name] = truth_lengths_stream(tracker, truth, streams[ablation.DEFAULT_STREAM], overrides,
                                                 description)
    if "raw" not in streams:
        raise ValueError(f"streams: expected a 'raw' stream to align on, got {sorted(streams)}")
    names = tuple(tracker.joint_names)
    joints = [j for j in truth.joints if j in names]
    raw_joints = {j: streams["raw"].positions_m[:, names.index(j)] for j in joints}
    progress(f"alignment ({alignment_method}): space and time, on the raw stream")
    # Both fits use the arm joints the comparison is about: the trackers' hips sit centimetres
    # off the anatomical centres and would tilt the fit.
    correlation_joints = [j for j in ARM_JOINTS if j in truth.joints]
    arm_truth = {j: truth.joints[j] for j in correlation_joints}
    chosen = alignment_module.align(tracker.timestamps_s, raw_joints, truth.timestamps_s, arm_truth,
                                    correlation_joints, method=alignment_method)
    other_method = "paper" if alignment_method == "fit" else "fit"
    other = alignment_module.align(tracker.timestamps_s, raw_joints, truth.timestamps_s, arm_truth,
                                   correlation_joints, method=other_method)
    t_ref = truth.timestamps_s
    aligned = {name: chosen.to_reference(tracker.timestamps_s, s.positions_m, t_ref) for name, s in streams.items()}

    errors = {name: error_table(positions, names, truth.joints) for name, positions in aligned.items()}

    bones = bone_joints(tracker.profile)
    truth_bones = {b: pair for b, pair in bones.items() if pair[0] in truth.joints and pair[1] in truth.joints}
    # Algorithm 2 freezes a bone after learn_frames observed frames (all of them here, where
    # the tracker reports every joint): the bone-length SD "after learning" starts there.
    learned_from = Config().learn_frames
    bone_table: Dict[str, Dict[str, BoneLength]] = {"ground_truth": {}}
    for bone, pair in truth_bones.items():
        length = np.linalg.norm(truth.joints[pair[1]] - truth.joints[pair[0]], axis=1)
        length = length[np.isfinite(length)]
        bone_table["ground_truth"][bone] = BoneLength(float(length.mean() * 1e3), float(length.std() * 1e3))
    limb_errors = {}
    for name, stream in streams.items():
        bone_table[name] = {}
        limb_errors[name] = {}
        for bone, pair in bones.items():
            length = lengths(stream.positions_m, list(names), pair)
            late = length[learned_from:][np.isfinite(length[learned_from:])]
            entry = BoneLength(float(np.nanmean(length) * 1e3), float(np.nanstd(length) * 1e3),
                               float(late.std() * 1e3) if late.size else float("nan"),
                               None if stream.bone_lengths_m is None else
                               float(stream.bone_lengths_m[-1, list(bones).index(bone)] * 1e3))
            bone_table[name][bone] = entry
            if bone in truth_bones:
                estimate = entry.mean_mm if entry.model_final_mm is None else entry.model_final_mm
                limb_errors[name][bone] = estimate - bone_table["ground_truth"][bone].mean_mm

    progress("jitter and lag")
    truth_stack = np.stack([truth.joints[j] for j in joints], axis=1)
    truth_acceleration = _acceleration(t_ref, low_pass(t_ref, truth_stack, GROUND_TRUTH_ACCELERATION_CUTOFF_HZ))
    jitter, lag = {}, {}
    raw_moved = alignment_module.apply_transform(chosen.transform, streams["raw"].positions_m)
    arm_columns = [names.index(j) for j in correlation_joints]
    raw_reference = alignment_module.resample(tracker.timestamps_s, raw_moved[:, arm_columns], t_ref + chosen.shift_s)
    start, stop, step = LAG_SEARCH_S
    candidates = np.arange(round(start / step), round(stop / step) + 1) * step
    for name, stream in streams.items():
        stack = aligned[name][:, [names.index(j) for j in joints]]
        error = np.linalg.norm(_acceleration(t_ref, stack) - truth_acceleration, axis=2)
        jitter[name] = float(np.nanmean(error))
        moved = alignment_module.apply_transform(chosen.transform, stream.positions_m)[:, arm_columns]

        def sample(times, moved=moved):
            shifted = alignment_module.resample(tracker.timestamps_s, moved, times)
            return {j: shifted[:, i] for i, j in enumerate(correlation_joints)}

        shift, _, _ = alignment_module.best_shift(
            sample, {j: raw_reference[:, i] for i, j in enumerate(correlation_joints)},
            t_ref + chosen.shift_s, candidates)
        # The stream at t + shift matches raw at t: a positive shift is the stream's delay.
        lag[name] = float(shift * 1e3)

    metrics = Experiment1Metrics(
        frames=FrameCounts(int(len(tracker.timestamps_s)), int(len(t_ref))),
        streams={name: {j: e.error for j, e in table.items()} for name, table in errors.items()},
        frames_compared={j: errors["raw"][j].frames for j in joints},
        offset_removed_mean_cm={name: {j: e.offset_removed_mean_cm for j, e in table.items()}
                                for name, table in errors.items()},
        descriptions={name: s.description for name, s in streams.items()},
        alignment=AlignmentMetrics(chosen.method, chosen.residual_m, chosen.shift_s, chosen.correlation, chosen.joint_shifts_s,
                                   OtherAlignment(other.method, other.residual_m, other.shift_s)),
        warnings=tuple(_warnings(chosen.residual_m, tracker.timestamps_s, t_ref)),
        score_residuals_mm={j: r * 1e3 for j, r in truth.residuals_m.items()},
        score_rejected=tuple(truth.rejected),
        bone_lengths=bone_table,
        limb_length_errors_mm=limb_errors,
        jitter_acceleration_error_m_s2=jitter,
        lag_ms=lag,
        cost_us_per_frame={name: s.cost_s * 1e6 / len(tracker.timestamps_s) for name, s in streams.items()},
    )
    return Experiment1(metrics, chosen, truth, streams, aligned, tracker.timestamps_s, names)
