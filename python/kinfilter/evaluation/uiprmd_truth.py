"""Arm joint centres from UI-PRMD's Vicon skin markers: the wrist as the midpoint of its two
markers, the shoulder and the elbow by SCoRE (``evaluation.score.fit_joint_centre``) between
segment frames built from the thorax, upper-arm and forearm markers.

The markers sit on the skin, so a joint centre is found functionally: the point fixed in both
adjacent segments' frames. All repetitions of one subject share one marker set-up, so the fit
pools their frames: each centre is one point in each segment's frame for the subject, found
over every exercise, which moves the joints through more of their range than any one does.
"""

from __future__ import annotations

import dataclasses
from typing import Dict, Sequence, Tuple

import numpy as np

from kinfilter.evaluation.score import fit_joint_centre
from kinfilter.formats import Recording

THORAX = ("C7", "T10", "CLAV", "STRN")
# The markers of each arm's segments, by side prefix ("L" or "R").
UPPER_ARM = ("SHO", "UPA", "ELB")
FOREARM = ("FRM", "WRA", "WRB")
WRIST_MARKERS = ("WRA", "WRB")
SIDES = {"Left": "L", "Right": "R"}


def segment_poses(markers: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Rotations (T, 3, 3) and origins (T, 3) of a rigid segment from its markers (T, M, 3),
    M >= 3: each frame the least-squares rigid fit (Kabsch) of the markers' shape in the first
    frame where all are present (its centroid the origin), over the markers present that frame;
    NaN at frames with fewer than three (a thorax marker lost for a whole repetition happens)."""
    markers = np.asarray(markers, dtype=np.float64)
    present = np.isfinite(markers).all(axis=2)
    if not present.all(axis=1).any():
        raise ValueError("markers: no frame has every marker of the segment")
    template = markers[np.argmax(present.all(axis=1))]
    template = template - template.mean(axis=0)
    weight = present.astype(np.float64)
    count = np.maximum(weight.sum(axis=1, keepdims=True), 1.0)
    seen = np.where(present[..., None], markers, 0.0)
    centroid = seen.sum(axis=1) / count
    template_centroid = weight @ template / count
    covariance = np.einsum("tm,tmi,tmj->tij", weight, seen - centroid[:, None], template - template_centroid[:, None])
    u, _, vt = np.linalg.svd(covariance)
    u[:, :, 2] *= np.sign(np.linalg.det(u @ vt))[:, None]
    rotations = u @ vt
    origins = centroid - np.einsum("tij,tj->ti", rotations, template_centroid)
    enough = present.sum(axis=1) >= 3
    rotations[~enough] = np.nan
    origins[~enough] = np.nan
    return rotations, origins


@dataclasses.dataclass(frozen=True)
class SubjectTruth:
    """One subject's joint centres: ``joints[repetition][joint]`` (N, 3) metres in the lab frame
    at that repetition's Vicon timestamps ``timestamps_s[repetition]``; ``residuals_m`` each SCoRE
    fit's RMS gap between its two segments' estimates; ``frames`` the pooled frames."""

    joints: Dict[str, Dict[str, np.ndarray]]
    timestamps_s: Dict[str, np.ndarray]
    residuals_m: Dict[str, float]
    frames: int


def subject_truth(recordings: Dict[str, Recording]) -> SubjectTruth:
    """The arm joint centres of every repetition (name -> Vicon recording) of one subject, the
    SCoRE fits pooled over them all."""
    if not recordings:
        raise ValueError("recordings: expected the Vicon recordings of one subject, got none")
    names = list(recordings)
    lengths = [len(recordings[n].timestamps_s) for n in names]
    pooled = np.concatenate([recordings[n].positions_m for n in names])
    marker_names = recordings[names[0]].joint_names

    def markers(labels: Sequence[str]) -> np.ndarray:
        return pooled[:, [marker_names.index(label) for label in labels]]

    thorax = segment_poses(markers(THORAX))
    centres: Dict[str, np.ndarray] = {}
    residuals: Dict[str, float] = {}
    for side, prefix in SIDES.items():
        upper_arm = segment_poses(markers([prefix + m for m in UPPER_ARM]))
        forearm = segment_poses(markers([prefix + m for m in FOREARM]))
        for joint, (a, b) in ((f"Shoulder{side}", (thorax, upper_arm)), (f"Elbow{side}", (upper_arm, forearm))):
            fit = fit_joint_centre(a[0], a[1], b[0], b[1])
            centres[joint] = fit.positions_m
            residuals[joint] = fit.residual_m
        centres[f"Wrist{side}"] = markers([prefix + m for m in WRIST_MARKERS]).mean(axis=1)
    bounds = np.cumsum([0] + lengths)
    joints = {n: {j: c[bounds[i]:bounds[i + 1]] for j, c in centres.items()} for i, n in enumerate(names)}
    return SubjectTruth(joints, {n: recordings[n].timestamps_s for n in names}, residuals, int(bounds[-1]))
