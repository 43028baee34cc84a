"""How the defaults of the model's stages were chosen: the goals of the defaults against the
tracker for each setting of a small grid on the paired KERAAL trials (docs/guide/model.md, "How
the defaults were chosen").

    .venv/bin/python benchmarks/python/defaults_grid.py [FOLDER of KERAAL trials; default: kinfilter.datasets' keraal/]

Each setting runs the evaluation's Experiment 1 with the defaults changed in the named knobs
alone: `length_prior_weight` with each `placement`, then `smoother_span_s`, then
`trust_clavicle_length_scale_m`, then `trust_neck_scale_m`. The columns are the aggregate
report's goals of the defaults.
"""

from __future__ import annotations

import sys
from pathlib import Path

from kinfilter import datasets
from kinfilter.evaluation import ablation, experiment1
from kinfilter.evaluation.report import paired_trials, trial_name
from kinfilter.evaluation.streams import Stream, kinfilter_stream
from kinfilter.formats import read

WEIGHTS = (0.0, 0.25, 0.5, 0.75, 1.0)
PLACEMENTS = ("fit", "angles")
SMOOTHER_SPANS_S = (0.15, 0.2, 0.3, 0.4, 0.5, 0.6)
CLAVICLE_SCALES_M = (0.02, 0.03, 0.05)
NECK_SCALES_M = (0.02, 0.03, 0.05)


def settings() -> dict:
    out = {f"{placement} w={w}": {"placement": placement, "length_prior_weight": w}
           for placement in PLACEMENTS for w in WEIGHTS}
    out.update({f"smoother_span_s={s}": {"smoother_span_s": s} for s in SMOOTHER_SPANS_S})
    out.update({f"trust_clavicle_length_scale_m={c}": {"trust_clavicle_length_scale_m": c}
                for c in CLAVICLE_SCALES_M})
    out.update({f"trust_neck_scale_m={c}": {"trust_neck_scale_m": c} for c in NECK_SCALES_M})
    return out


def main(folder: Path) -> None:
    grid = settings()
    per_trial, length_errors = {}, {}
    for kinect, vicon in paired_trials(folder):
        tracker, targets = read(kinect, format="keraal_kinect"), read(vicon, format="keraal_vicon")
        streams = {"raw": Stream(tracker.positions_m, None, "the tracker's own joints")}
        for name, overrides in grid.items():
            streams[name] = kinfilter_stream(tracker, True, None, overrides)
        metrics = experiment1.run(tracker, targets, streams).metrics
        name = trial_name(kinect)
        per_trial[name] = ablation.rows(metrics, list(grid))
        length_errors[name] = metrics.limb_length_errors_mm
        print(f"evaluated {name}", file=sys.stderr)
    print("| setting | CTK worst joint (x raw) | RTK and ELK mean (x raw) | largest jitter (x raw) "
          "| largest lag (ms) | arm lengths vs SCoRE (mm) |")
    print("|---|---|---|---|---|---|")
    # Three decimals: the goals sit at 0.90 and 1.00, where two would hide which side a setting is on.
    for setting in grid:
        rows = {trial: {ablation.DEFAULT_STREAM: table[setting]} for trial, table in per_trial.items()}
        errors = {trial: {ablation.DEFAULT_STREAM: e[setting]} for trial, e in length_errors.items()}
        measured = [g.measured for g in ablation.goals(rows, errors)]
        print("| " + setting + " | " + " | ".join("–" if m is None else f"{m:.3f}" for m in measured) + " |")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else datasets.keraal("Kinect", "CTK").parent)
