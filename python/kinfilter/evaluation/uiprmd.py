"""The default filter on UI-PRMD's Kinect v2 repetitions against Vicon joint centres.

Each repetition's Kinect file is paired with its Vicon file by name. The truth is SCoRE centres
pooled over the subject's repetitions (``uiprmd_truth``). A pair is aligned on its raw arm
joints as Sec. 5.1.2 aligns a trial (``alignment.align``: a rigid fit and the shift of best
cross-correlation, re-estimated in turn); the truth is then resampled to the Kinect's own times
and every stream compared there, at the frames the tracker gave. Figures are per joint the mean
distance over the pair's frames (m), the filtered stream's over the raw one's ("ratio"), and the
jitter: the mean size of the second difference of the arm joints from frame to frame.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from kinfilter.evaluation import alignment
from kinfilter.evaluation.experiment1 import MAX_ALIGNMENT_RESIDUAL_M, bone_joints
from kinfilter.evaluation.metrics import ARM_BONES, ARM_JOINTS
from kinfilter.evaluation.streams import kinfilter_stream
from kinfilter.evaluation.uiprmd_truth import SubjectTruth
from kinfilter.formats import Recording

# The repetitions were cut apart on the two systems: a lag of a few tenths of a second is usual,
# so the search spans twice the largest seen.
MAX_SHIFT_S = 1.0
_REPETITION = re.compile(r"^m(\d\d)_s(\d\d)_e(\d\d)$")


@dataclasses.dataclass(frozen=True)
class Pair:
    """A repetition's two files: ``name`` mXX_sYY_eZZ, its subject and exercise ("02", "01")."""

    name: str
    subject: str
    exercise: str
    kinect: Path
    vicon: Path


def pairs(folder: Path, subjects: Optional[Sequence[str]] = None) -> Tuple[List[Pair], Dict[str, str]]:
    """The repetitions of a folder laid out as UI-PRMD's (``Kinect/Positions``, ``Vicon/Positions``)
    of the given subjects (None: all), and those left out for want of a Vicon file (name -> why).
    ValueError naming ``folder`` when it holds none."""
    folder = Path(folder)
    kinect_folder = folder / "Kinect" / "Positions"
    if not kinect_folder.is_dir():
        raise ValueError(f"folder: expected a UI-PRMD folder with Kinect/Positions and Vicon/Positions, "
                         f"got {str(folder)!r}")
    found, unpaired = [], {}
    for kinect in sorted(kinect_folder.glob("m??_s??_e??_positions.txt*")):
        match = _REPETITION.match(kinect.name.split("_positions")[0])
        if match is None or (subjects is not None and match.group(2) not in subjects):
            continue
        vicon = folder / "Vicon" / "Positions" / kinect.name
        if vicon.is_file():
            found.append(Pair(match.group(0), match.group(2), match.group(1), kinect, vicon))
        else:
            unpaired[match.group(0)] = "no Vicon file"
    if not found:
        raise ValueError(f"folder: no Kinect/Vicon pair of subjects {list(subjects or []) or 'any'} in {str(folder)!r}")
    return found, unpaired


@dataclasses.dataclass(frozen=True)
class PairMetrics:
    """One repetition: its alignment, each arm joint's mean error (m) raw and filtered, the
    jitter (m a frame) of both, and the arm bones the filter learned beside the truth's mean."""

    subject: str
    exercise: str
    kinect_frames: int
    vicon_frames: int
    shift_s: float
    alignment_residual_m: float
    correlation: float
    raw_error_m: Dict[str, float]
    filtered_error_m: Dict[str, float]
    raw_jitter_m: float
    filtered_jitter_m: float
    learned_bone_m: Dict[str, float]
    truth_bone_m: Dict[str, float]


def rejection(aligned: alignment.Alignment) -> Optional[str]:
    """Why a pair's alignment is not to be trusted, or None."""
    if abs(aligned.shift_s) >= MAX_SHIFT_S - 0.02:
        return f"time alignment failed: the best shift {aligned.shift_s:+.2f} s is at the search's edge"
    if aligned.residual_m > MAX_ALIGNMENT_RESIDUAL_M:
        return (f"space alignment failed: the rigid fit leaves {aligned.residual_m * 100:.1f} cm "
                f"(over {MAX_ALIGNMENT_RESIDUAL_M * 100:.0f} cm)")
    return None


def _jitter_m(positions: np.ndarray) -> float:
    """The mean size of the arm joints' second difference (T, J, 3) from frame to frame."""
    second = np.diff(positions, n=2, axis=0)
    return float(np.nanmean(np.linalg.norm(second, axis=2)))


def evaluate_pair(pair: Pair, kinect: Recording, truth: SubjectTruth) -> Tuple[Optional[PairMetrics], Optional[str]]:
    """(the pair's figures, None), or (None, why it is rejected)."""
    names = list(kinect.joint_names)
    joints = truth.joints[pair.name]
    truth_t = truth.timestamps_s[pair.name]
    raw = {j: kinect.joint(j) for j in ARM_JOINTS}
    try:
        aligned = alignment.align(kinect.timestamps_s, raw, truth_t, {j: joints[j] for j in ARM_JOINTS},
                                  ARM_JOINTS, max_shift_s=MAX_SHIFT_S)
    except ValueError as error:
        return None, f"alignment failed: {error}"
    why = rejection(aligned)
    if why is not None:
        return None, why
    filtered = kinfilter_stream(kinect, learn=True, placement=None)
    columns = [names.index(j) for j in ARM_JOINTS]
    # The truth at the Kinect's times: the tracker at t + shift matches the reference at t.
    truth_stack = np.stack([joints[j] for j in ARM_JOINTS], axis=1)
    at_kinect = alignment.resample(truth_t, truth_stack, kinect.timestamps_s - aligned.shift_s)

    compared = np.isfinite(at_kinect).all(axis=2) & np.isfinite(kinect.positions_m[:, columns]).all(axis=2)
    if not compared.any(axis=0).all():
        return None, f"no frame compares {ARM_JOINTS[int(np.argmin(compared.any(axis=0)))]}: its markers are lost"

    def errors(positions: np.ndarray) -> Dict[str, float]:
        gap = np.linalg.norm(alignment.apply_transform(aligned.transform, positions[:, columns]) - at_kinect, axis=2)
        return {j: float(gap[compared[:, i], i].mean()) for i, j in enumerate(ARM_JOINTS)}

    bone_names = list(bone_joints(kinect.profile))
    arm_bones = {b: ends for b, ends in bone_joints(kinect.profile).items() if b in ARM_BONES}
    return PairMetrics(
        pair.subject, pair.exercise, len(kinect.timestamps_s), len(truth_t), aligned.shift_s, aligned.residual_m,
        aligned.correlation, errors(kinect.positions_m), errors(filtered.positions_m),
        _jitter_m(kinect.positions_m[:, columns]), _jitter_m(filtered.positions_m[:, columns]),
        {b: float(filtered.bone_lengths_m[-1, bone_names.index(b)]) for b in arm_bones},
        {b: float(np.nanmean(np.linalg.norm(joints[c] - joints[a], axis=1))) for b, (a, c) in arm_bones.items()},
    ), None


@dataclasses.dataclass(frozen=True)
class Summary:
    """Figures over a group of pairs: each arm joint's mean error over the pairs (m) raw and
    filtered and their ratio; the worst arm joint's ratio of each pair, averaged over the pairs;
    the jitter's ratio (the filtered mean over the raw mean); the learned and the Vicon arm bones
    (m, means over the pairs)."""

    pairs: int
    raw_error_m: Dict[str, float]
    filtered_error_m: Dict[str, float]
    ratio: Dict[str, float]
    arm_ratio: float
    worst_joint_ratio: float
    jitter_ratio: float
    learned_bone_m: Dict[str, float]
    truth_bone_m: Dict[str, float]


def summary(group: Sequence[PairMetrics]) -> Summary:
    def mean(values) -> float:
        return float(np.mean(list(values)))

    raw = {j: mean(p.raw_error_m[j] for p in group) for j in ARM_JOINTS}
    filtered = {j: mean(p.filtered_error_m[j] for p in group) for j in ARM_JOINTS}
    worst = mean(max(p.filtered_error_m[j] / p.raw_error_m[j] for j in ARM_JOINTS) for p in group)
    return Summary(
        len(group), raw, filtered, {j: filtered[j] / raw[j] for j in ARM_JOINTS},
        mean(filtered.values()) / mean(raw.values()), worst,
        mean(p.filtered_jitter_m for p in group) / mean(p.raw_jitter_m for p in group),
        {b: mean(p.learned_bone_m[b] for p in group) for b in ARM_BONES},
        {b: mean(p.truth_bone_m[b] for p in group) for b in ARM_BONES},
    )


@dataclasses.dataclass(frozen=True)
class UiprmdMetrics:
    """The whole run: the pairs evaluated and those rejected (name -> why), each subject's SCoRE
    residuals (mm) and pooled Vicon frames, the summaries overall, per subject and per exercise,
    every pair's figures, and the run's wall time."""

    folder: str
    pairs_evaluated: int
    rejected: Dict[str, str]
    score_residuals_mm: Dict[str, Dict[str, float]]
    score_frames: Dict[str, int]
    overall: Summary
    per_subject: Dict[str, Summary]
    per_exercise: Dict[str, Summary]
    per_pair: Dict[str, PairMetrics]
    runtime_s: float


def grouped(per_pair: Dict[str, PairMetrics], key) -> Dict[str, Summary]:
    """Summaries of the pairs grouped by ``key(pair)``, in the keys' order."""
    groups: Dict[str, List[PairMetrics]] = {}
    for metrics in per_pair.values():
        groups.setdefault(key(metrics), []).append(metrics)
    return {k: summary(groups[k]) for k in sorted(groups)}
