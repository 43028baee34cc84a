"""Each stage's part: kinfilter's stages switched on one after another, scored against raw.

The rows run with learned lengths and the default placement. Errors are ratios to the raw
tracker's, per arm joint (``ARM_JOINTS`` present in the ground truth): below 1 the
stream is nearer the truth than the tracker. Jitter is the evaluation's acceleration error,
also as a ratio to raw's; lag is the added delay against raw found by cross-correlation.
"""

from __future__ import annotations

from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from kinfilter.evaluation.metrics import ARM_BONES, ARM_JOINTS, AblationRow, Experiment1Metrics, Goal
from kinfilter.evaluation.render import Table

# (stream, what it adds, config overrides). The defaults' row is the evaluation's
# `adaptive_lengths` stream, which is not computed twice; the last row is their alternative.
DEFAULT_STREAM = "adaptive_lengths"
STAGES = (
    ("stage_tracker_confidence", "Algorithms 1 and 2 with the tracker's confidence only (no tests of the "
     "observations, Eq. (1)'s hold, no smoother, Eq. (3)'s lengths)",
     {"trust_enabled": False, "smoother_span_s": 0.0, "length_prior_weight": 0.0}),
    ("stage_model_confidence", "+ the model's trust in each observation (bone lengths, limits, speed, swaps)",
     {"smoother_span_s": 0.0, "length_prior_weight": 0.0}),
    ("stage_stand_in_predict", "+ the predicting stand-in instead of Eq. (1)'s hold",
     {"smoother_span_s": 0.0, "stand_in_mode": "predict", "length_prior_weight": 0.0}),
    ("stage_smoother", "the model's trust, hold, + the fixed-lag smoother", {"length_prior_weight": 0.0}),
    (DEFAULT_STREAM, "the defaults: the model's trust, hold, the smoother, + the anatomical lengths "
     "(half the prior's, half the tracker's)", {}),
    ("stage_placement_angles", "the defaults with placement \"angles\" instead of \"fit\"",
     {"placement": "angles"}),
)
# Not stages but references: the defaults with the arm bones fixed at the ground truth's (SCoRE)
# lengths, the rest at the defaults' final learned ones, in each placement: how far exact lengths
# take the goals. (stream, description, config overrides)
TRUTH_LENGTHS = (
    ("truth_arm_lengths", "reference: the defaults with the arm bones at the ground truth's lengths", {}),
    ("truth_arm_lengths_angles", "reference: the same with placement \"angles\"", {"placement": "angles"}),
)
MAX_ARM_LENGTH_ERROR_MM = 20.0
# One Kinect v2 frame: the lag the goals allow.
FRAME_MS = 1e3 / 30.0


def rows(metrics: Experiment1Metrics, names: Optional[Sequence[str]] = None) -> Dict[str, AblationRow]:
    """Per stage stream and the truth-lengths references where they were run (or per stream of ``names``) of
    one trial's Experiment 1 metrics."""
    raw = metrics.streams["raw"]
    joints = [j for j in ARM_JOINTS if j in raw]
    if names is None:
        names = [stage for stage, _, _ in STAGES]
        names += [name for name, _, _ in TRUTH_LENGTHS if name in metrics.streams]
    jitter, lag = metrics.jitter_acceleration_error_m_s2, metrics.lag_ms
    out = {}
    for name in names:
        table = metrics.streams[name]
        ratios = {j: table[j].mean_cm / raw[j].mean_cm for j in joints}
        out[name] = AblationRow(ratios, float(np.mean(list(ratios.values()))), float(max(ratios.values())),
                                jitter[name] / jitter["raw"], lag[name] - lag["raw"])
    return out


def goals(per_trial: Dict[str, Dict[str, AblationRow]],
          length_errors: Optional[Dict[str, Dict[str, Dict[str, float]]]] = None) -> Tuple[Goal, ...]:
    """The goals of "Better than the tracker" for the defaults, from each trial's ``rows``
    (trial names starting with the exercise: CTK well tracked, RTK and ELK where the Kinect
    fails) and each trial's ``limb_length_errors_mm`` (stream -> bone -> learned minus SCoRE
    length). A goal whose trials are missing is "not measured"."""
    by_exercise = {name.split("-")[0]: trial[DEFAULT_STREAM] for name, trial in per_trial.items()
                   if DEFAULT_STREAM in trial}
    out = []

    def goal(text: str, measured, target: str, met) -> None:
        status = "not measured" if measured is None else ("met" if met else "missed")
        out.append(Goal(text, target, measured, status))

    ctk = by_exercise.get("CTK")
    goal("CTK: no arm joint worse than raw", None if ctk is None else ctk.worst_error_ratio, "<= 1.00 x raw",
         ctk is not None and ctk.worst_error_ratio <= 1.0)
    failing = [by_exercise[e].mean_error_ratio for e in ("RTK", "ELK") if e in by_exercise]
    mean = float(np.mean(failing)) if len(failing) == 2 else None
    goal("RTK and ELK: mean arm-joint error, averaged over the two", mean, "<= 0.90 x raw",
         mean is not None and mean <= 0.90)
    jitter = max((t.jitter_ratio for t in by_exercise.values()), default=None)
    goal("jitter on every trial (the largest)", jitter, "<= 0.40 x raw", jitter is not None and jitter <= 0.40)
    lag = max((abs(t.lag_ms) for t in by_exercise.values()), default=None)
    goal("added lag against raw on every trial (the largest)", lag, f"<= {FRAME_MS:.0f} ms (one frame)",
         lag is not None and lag <= FRAME_MS)
    errors = [abs(e) for trial in (length_errors or {}).values()
              for bone, e in trial.get(DEFAULT_STREAM, {}).items() if bone in ARM_BONES]
    mean = float(np.mean(errors)) if errors else None
    goal("learned arm lengths against SCoRE's, mean |difference| over every arm bone of every trial", mean,
         f"<= {MAX_ARM_LENGTH_ERROR_MM:.0f} mm", mean is not None and mean <= MAX_ARM_LENGTH_ERROR_MM)
    return tuple(out)


def table(stage_rows: Dict[str, AblationRow], joints: Sequence[str]) -> Table:
    """A report table: one row per stage, the ratio at each arm joint, mean, worst, jitter, lag."""
    descriptions = {name: text for name, text, _ in STAGES}
    descriptions.update({name: text for name, text, _ in TRUTH_LENGTHS})
    header = ["stage", *[f"{j} (x raw)" for j in joints], "mean (x raw)", "worst (x raw)",
              "jitter (x raw)", "added lag (ms)"]
    body = []
    for name, r in stage_rows.items():
        body.append([descriptions[name], *[f"{r.error_ratio[j]:.2f}" if j in r.error_ratio else "–" for j in joints],
                     f"{r.mean_error_ratio:.2f}", f"{r.worst_error_ratio:.2f}", f"{r.jitter_ratio:.2f}",
                     f"{r.lag_ms:.0f}"])
    return Table(header, body)
