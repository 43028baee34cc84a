"""The evaluation's results as typed, immutable objects, and their one writer to JSON.

Each class's fields are the keys of ``metrics.json`` in order, so the file's layout is read off
these definitions: ``to_json`` writes a dataclass as an object of its fields, a mapping as an
object (stream, joint, bone and trial names are data, not fields), a tuple or list as an array
and NaN as null. Two field markers shape the file: ``omitted_if_none`` leaves a field out where
it does not apply (the ground truth's bones have no model length), and ``flattened`` writes a
nested result's fields in place (a trial's file is flat). Units are in the names: ``_cm``,
``_mm``, ``_m``, ``_s``, ``_ms``, ``_m_s2``, ``_us``; a ``_ratio`` is to the raw tracker's figure.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Dict, Optional, Tuple, Union

import numpy as np

# The joints and bones every table scores, here at the bottom of the evaluation's modules so that
# each of them can name them. Sec. 5.1.2 aligns in time on hand, elbow and shoulder; the tracker's
# "hand" of the paper (OpenNI's) is the wrist of Kinect v2, where the ground truth has its centre.
# The arm joints of Table 1, which also carry the time alignment's cross-correlation (Sec. 5.1.2).
ARM_JOINTS = ("WristRight", "ElbowRight", "ShoulderRight", "WristLeft", "ElbowLeft", "ShoulderLeft")
# Their bones, of Table 3 and of the learned-lengths goal.
ARM_BONES = ("upper_arm_right", "forearm_right", "upper_arm_left", "forearm_left")


def omitted_if_none():
    """A field left out of the JSON when it is None (it does not apply to this entry)."""
    return dataclasses.field(default=None, metadata={"omitted_if_none": True})


def flattened():
    """A nested result whose fields the JSON writes in place of the field."""
    return dataclasses.field(metadata={"flattened": True})


@dataclasses.dataclass(frozen=True)
class JointError:
    """One joint's Euclidean distance from the reference over the compared frames (Table 1)."""

    mean_cm: float
    sd_cm: float


# stream -> joint -> its error.
ErrorTable = Dict[str, Dict[str, JointError]]


@dataclasses.dataclass(frozen=True)
class ComparedJoint:
    """``experiment1.error_table``'s entry: the error, the frames compared, and the mean error
    left once the joint's mean offset from the truth is taken away."""

    error: JointError
    frames: int
    offset_removed_mean_cm: float


@dataclasses.dataclass(frozen=True)
class FrameCounts:
    """Frames of the trial's two recordings."""

    tracker: int
    reference: int


@dataclasses.dataclass(frozen=True)
class OtherAlignment:
    """The alignment method the tables do not use, for comparison."""

    method: str
    residual_m: float
    shift_s: float


@dataclasses.dataclass(frozen=True)
class AlignmentMetrics:
    """The rigid transform and time shift every stream shares (Sec. 5.1.2): RMS residual of the
    raw stream's fit, the tracker's shift against the reference, the mean correlation at it,
    each arm joint's own cross-correlation peak, and the other method's fit."""

    method: str
    residual_m: float
    shift_s: float
    correlation: float
    joint_shifts_s: Dict[str, float]
    other_method: OtherAlignment


@dataclasses.dataclass(frozen=True)
class BoneLength:
    """A bone's length over a trial (Table 3): mean and SD over the frames; for a stream, the SD
    over the frames after Algorithm 2's learn_frames (NaN if none), and for a stream with a
    model its model's final length. The ground truth has neither."""

    mean_mm: float
    sd_mm: float
    sd_after_learning_mm: Optional[float] = omitted_if_none()
    model_final_mm: Optional[float] = omitted_if_none()


@dataclasses.dataclass(frozen=True)
class PooledBoneLength:
    """A bone over several trials: the largest of the trials' SDs after learning."""

    sd_after_learning_mm: float


@dataclasses.dataclass(frozen=True)
class Experiment1Metrics:
    """Experiment 1 on one trial (Sec. 5.1), every stream against the SCoRE joint centres.
    ``bone_lengths`` has the ground truth under "ground_truth" beside the streams;
    ``limb_length_errors_mm`` is each stream's learned (or mean) length minus the truth's;
    ``cost_us_per_frame`` is timed from Python, not a benchmark (``kinfilter bench`` is)."""

    frames: FrameCounts
    streams: ErrorTable
    frames_compared: Dict[str, int]
    offset_removed_mean_cm: Dict[str, Dict[str, float]]
    descriptions: Dict[str, str]
    alignment: AlignmentMetrics
    warnings: Tuple[str, ...]
    score_residuals_mm: Dict[str, float]
    score_rejected: Tuple[str, ...]
    bone_lengths: Dict[str, Dict[str, BoneLength]]
    limb_length_errors_mm: Dict[str, Dict[str, float]]
    jitter_acceleration_error_m_s2: Dict[str, float]
    lag_ms: Dict[str, float]
    cost_us_per_frame: Dict[str, float]


@dataclasses.dataclass(frozen=True)
class GroupShare:
    """Table 4: the frames a group of joints was scored on and the percentage in the truth's
    category (NaN where no frame was scored)."""

    frames: int
    correct_percent: float


@dataclasses.dataclass(frozen=True)
class CategoryShares:
    """A stream's Table 4 row: the hands (the wrist centres), and the elbows where the ground
    truth has them."""

    hands: GroupShare
    elbows: Optional[GroupShare] = omitted_if_none()


@dataclasses.dataclass(frozen=True)
class Experiment2Metrics:
    """Experiment 2 on a paired trial (Sec. 5.2): the reference, Theta_d, the ground truth's
    frames per category (joint -> ``experiment2.CATEGORIES`` name -> frames), and each stream's
    shares."""

    reference: str
    theta_m: float
    truth_categories: Dict[str, Dict[str, int]]
    streams: Dict[str, CategoryShares]


@dataclasses.dataclass(frozen=True)
class PooledExperiment2:
    """Experiment 2 over several trials: each stream's hands, pooled over the trials' frames."""

    streams: Dict[str, CategoryShares]


@dataclasses.dataclass(frozen=True)
class SimulatedShares:
    """A stream's Experiment 2 on the simulated tracker, against the torso and the head, over all
    frames and over the frames where the hand was hidden."""

    torso: CategoryShares
    torso_hidden_frames: CategoryShares
    head: CategoryShares
    head_hidden_frames: CategoryShares


@dataclasses.dataclass(frozen=True)
class FlipCase:
    """The whole-body flip's case (``evaluation.flips``, SIMULATED): ``spans`` stretches of the
    clean motion (``frames`` frames in all) with its left and right labels exchanged; per stream,
    the share of those frames with the left wrist on the performer's left (percent), the arm
    joints' mean error against the clean motion over them (cm), and for kinfilter's streams the
    joint-frames flagged ``swap_repaired`` over the whole motion."""

    source: str
    spans: int
    frames: int
    left_wrist_on_left_percent: Dict[str, float]
    arm_error_cm: Dict[str, float]
    swap_repaired_joints: Dict[str, int]


@dataclasses.dataclass(frozen=True)
class SimulatedMetrics:
    """Every stream on a simulated tracker against the clean motion: ``events_frames`` the frames
    hit by each failure mode, per-joint errors, Experiment 2, the arm bones' length SD; ``figure``
    the file of the camera-distance plot where the report draws it apart (the CMU walk); ``flips``
    the whole-body flip's case on the same clean motion (the CMU walk)."""

    simulated: bool = dataclasses.field(default=True, init=False)
    source: str
    frames: int
    events_frames: Dict[str, int]
    streams: ErrorTable
    experiment2: Dict[str, SimulatedShares]
    bone_length_sd_mm: Dict[str, Dict[str, float]]
    figure: Optional[str] = omitted_if_none()
    flips: Optional[FlipCase] = omitted_if_none()


@dataclasses.dataclass(frozen=True)
class Goal:
    """A goal of the report: its text, the target ("<= 0.90 x raw"), the measured value (None if
    not measured), the status ("met", "missed", "missed by ...", "not measured") and, for the
    goals of ``aggregate.GOALS``, the per-joint or per-bone figures behind the value."""

    goal: str
    target: str
    measured: Optional[float]
    status: str
    detail: Optional[str] = omitted_if_none()


@dataclasses.dataclass(frozen=True)
class AblationRow:
    """A stream of ``ablation``: per arm joint its mean error over raw's, their mean and worst,
    its jitter over raw's, and its lag minus raw's (ms)."""

    error_ratio: Dict[str, float]
    mean_error_ratio: float
    worst_error_ratio: float
    jitter_ratio: float
    lag_ms: float


@dataclasses.dataclass(frozen=True)
class TrialMetrics:
    """One paired KERAAL trial: its files, Experiment 1 (written flat), Experiment 2, the
    simulated failures on its ground truth, the goals and each stage's part."""

    trial: str
    kinect_file: str
    vicon_file: str
    experiment1: Experiment1Metrics = flattened()
    experiment2: Experiment2Metrics
    simulated: SimulatedMetrics
    goals: Tuple[Goal, ...]
    ablation: Dict[str, AblationRow]


@dataclasses.dataclass(frozen=True)
class TrialSummary:
    """A trial's part of the aggregate."""

    streams: ErrorTable
    goals: Tuple[Goal, ...]
    ablation: Dict[str, AblationRow]


@dataclasses.dataclass(frozen=True)
class AggregateMetrics:
    """Several trials: errors pooled over every compared frame, the lag averaged, each trial's
    alignment and SCoRE residuals, the goals of the defaults (``stage_goals``, from the trials'
    ablation rows) and the pooled goals; the simulator on the CMU walk where it ran."""

    trials: Tuple[str, ...]
    streams: ErrorTable
    lag_ms: Dict[str, float]
    alignment: Dict[str, AlignmentMetrics]
    score_residuals_mm: Dict[str, Dict[str, float]]
    experiment2: PooledExperiment2
    per_trial: Dict[str, TrialSummary]
    stage_goals: Tuple[Goal, ...]
    bone_lengths: Dict[str, Dict[str, PooledBoneLength]]
    goals: Tuple[Goal, ...]
    simulated_cmu: Optional[SimulatedMetrics] = omitted_if_none()


Result = Union[TrialMetrics, AggregateMetrics, SimulatedMetrics]


def to_json(value):
    """The JSON value of a result: see the module's note."""
    if dataclasses.is_dataclass(value):
        out = {}
        for field in dataclasses.fields(value):
            item = getattr(value, field.name)
            if field.metadata.get("flattened"):
                out.update(to_json(item))
            elif not (item is None and field.metadata.get("omitted_if_none")):
                out[field.name] = to_json(item)
        return out
    if isinstance(value, dict):
        return {str(k): to_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_json(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return None if math.isnan(float(value)) else float(value)
    if isinstance(value, np.integer):
        return int(value)
    return value
