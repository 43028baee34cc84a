"""The report's content as blocks (``render.Heading``, ``Paragraph``, ``Table``, ``Figure``), in
the order they appear, from a trial's or the aggregate's metrics; render.py writes them as
Markdown and HTML."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, List, Sequence

import numpy as np

from kinfilter.evaluation import ablation, experiment1
from kinfilter.evaluation.metrics import (AggregateMetrics, ErrorTable, Experiment1Metrics, FlipCase, Goal,
                                          SimulatedMetrics, TrialMetrics)
from kinfilter.evaluation.render import Block, Figure, Heading, Paragraph, Table
from kinfilter.evaluation.streams import DEFAULT_PLACEMENT, PLACEMENTS
from kinfilter.formats.keraal_kinect import KINECT_RATE_HZ
from kinfilter.formats.keraal_vicon import VICON_RATE_HZ

# The report states every length in millimetres (metrics.json keeps the metrics' own units).
MM_PER_CM = 10.0


def fmt(value, digits=1) -> str:
    return "–" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


def _table1(streams: ErrorTable, joints: Sequence[str]) -> Table:
    present = [j for j in joints if any(j in t for t in streams.values())]
    header = ["stream"] + [f"{j} mean ± SD (mm)" for j in present]
    rows = [[name] + [f"{fmt(t[j].mean_cm * MM_PER_CM, 0)} ± {fmt(t[j].sd_cm * MM_PER_CM, 0)}" if j in t else "–"
                      for j in present]
            for name, t in streams.items()]
    return Table(header, rows)


def _goal_class(status: str) -> str:
    """The HTML class of a goal's row, which colours it: met, missed or not measured."""
    return "met" if status == "met" else "missed" if status.startswith("missed") else "unmeasured"


def _goal_table(goal_list: Sequence[Goal]) -> Table:
    return Table(["goal", "target", "measured", "status", "detail"],
            [[g.goal, g.target, fmt(g.measured, 2), g.status, g.detail] for g in goal_list],
            [_goal_class(g.status) for g in goal_list])


def _peer_table(metrics: Experiment1Metrics) -> Table:
    rows = []
    for stream, table in metrics.streams.items():
        arm = [table[j].mean_cm for j in experiment1.ARM_JOINTS if j in table]
        bones = metrics.bone_lengths[stream]
        rows.append([stream, fmt(float(np.mean(arm)) * MM_PER_CM), fmt(float(np.mean([bones[b].sd_mm for b in experiment1.ARM_BONES]))),
                     fmt(metrics.jitter_acceleration_error_m_s2[stream], 2), fmt(metrics.lag_ms[stream], 0),
                     fmt(metrics.cost_us_per_frame[stream], 0)])
    return Table(["stream", "arm joints mean error (mm)", "arm bone-length SD (mm)",
                      "jitter: mean acceleration error (m/s²)", "added lag vs raw (ms)", "cost (µs/frame)"], rows)


def _placement_sentence(streams: ErrorTable) -> str:
    means = {}
    for placement in PLACEMENTS:
        for stem in ("adaptive_lengths", "fixed_lengths"):
            name = stem if placement == DEFAULT_PLACEMENT else f"{stem}_{placement}"
            if name in streams:
                means.setdefault(stem, {})[placement] = float(np.mean(
                    [streams[name][j].mean_cm for j in experiment1.ARM_JOINTS if j in streams[name]]))
    parts = []
    for stem, by in means.items():
        if len(by) >= 2:
            best = min(by, key=by.get)
            listed = ", ".join(f"{placement} {mean * MM_PER_CM:.1f} mm" for placement, mean in by.items())
            parts.append(f"{stem}: placement '{best}' has the lowest mean arm-joint error ({listed})")
    return "; ".join(parts) + "." if parts else "Placements not compared."


def trial_blocks(metrics: TrialMetrics, figures: Dict[str, Path], title: str) -> List[Block]:
    e1, e2 = metrics.experiment1, metrics.experiment2
    a = e1.alignment
    blocks = [
        Heading(1, title),
        Paragraph(f"Kinect v2 file {metrics.kinect_file} ({e1.frames.tracker} frames, {KINECT_RATE_HZ:g} Hz) "
              f"against the ART targets {metrics.vicon_file} ({e1.frames.reference} frames, "
              f"{VICON_RATE_HZ:g} Hz). Ground "
              f"truth: SCoRE joint centres. All streams share one alignment and shift, estimated on the raw stream."),
        Heading(2, "Goals"),
        _goal_table(metrics.goals),
        *[Paragraph(f"Warning: {w}.") for w in e1.warnings],
        Heading(2, "Each stage's part"),
        ablation.table(metrics.ablation, experiment1.ARM_JOINTS),
        Heading(2, "What the filter did to the poses"),
        Figure(figures["poses"].name, "Raw (grey), filtered (blue, adaptive_lengths) and ground-truth (black, "
                                       "SCoRE centres of the arms) skeletons at the worst raw frame and at the frame "
                                       "where the filter moved a joint most, from the camera and from the side."),
        Figure(figures["arm_trajectories"].name, "Arm joints over time, raw (dashed) against filtered (solid) and "
                                                  "ground truth (dotted), along the camera's axes."),
        Heading(2, "Experiment 1: position errors per joint (Table 1 analogue)"),
        _table1(e1.streams, experiment1.ARM_JOINTS),
        Paragraph(_placement_sentence(e1.streams)),
        Paragraph("The same errors with each joint's mean offset from the ground truth taken away (mean, mm): "
              "the part of the error that is not a constant displacement of the tracker's joint."),
        Table(["stream"] + [j for j in experiment1.ARM_JOINTS if j in e1.streams["raw"]],
         [[s] + [fmt(t[j] * MM_PER_CM, 0) for j in experiment1.ARM_JOINTS if j in t]
          for s, t in e1.offset_removed_mean_cm.items()]),
        Paragraph("Streams: " + "; ".join(f"{k}: {v}" for k, v in e1.descriptions.items()) + "."),
        Heading(2, "Alignment"),
        Table(["method", "RMS residual (mm)", "shift (ms)", "mean correlation"],
         [[a.method, fmt(a.residual_m * 1e3, 1), fmt(a.shift_s * 1e3, 0), fmt(a.correlation, 3)],
          [a.other_method.method, fmt(a.other_method.residual_m * 1e3, 1),
           fmt(a.other_method.shift_s * 1e3, 0), "–"]]),
        Paragraph("'fit' is the least-squares rigid fit over every joint and frame; 'paper' is Eq. (4)-(5) on the "
              "four most spread corresponding points. The tables use 'fit'."),
        Heading(2, "SCoRE joint centres"),
        Table(["joint", "RMS residual (mm)", "used"],
         [[j, fmt(r, 1), "no (fit failed)" if j in e1.score_rejected else "yes"]
          for j, r in e1.score_residuals_mm.items()]),
        Heading(2, "Bone lengths (Table 3 analogue)"),
        _bone_table(e1),
        Figure(figures["fig6"].name, "Right forearm length over time (Fig. 6 analogue)."),
        Heading(2, "kinfilter and its peers"),
        _peer_table(e1),
        Heading(2, "Experiment 2: hands and elbows against the torso (Table 4 analogue)"),
        Paragraph(f"Reference: the torso (mean of the shoulder and hip centres; no head reference, as the ART "
              f"head target sits on the skull where no SCoRE centre can be fitted); Theta_d = "
              f"{e2.theta_m * 1e3:.0f} mm. Ground-truth categories, frames: "
              + "; ".join(f"{j} " + ", ".join(f"{n} {category.replace('_', ' ')}" for category, n in counts.items())
                          for j, counts in e2.truth_categories.items()) + "."),
        Table(["stream", "hands correct (%)", "elbows correct (%)"],
         [[s, fmt(v.hands.correct_percent), fmt(None if v.elbows is None else v.elbows.correct_percent)]
          for s, v in e2.streams.items()]),
        Figure(figures["fig7"].name, "Camera-joint distance (Fig. 7/8 analogue)."),
    ]
    blocks += _simulated_blocks(metrics.simulated, "SIMULATED tracker failures on this trial's ground truth")
    blocks.append(Figure(figures["fig8"].name, "SIMULATED: camera distance of the left hand."))
    return blocks


def _bone_table(metrics: Experiment1Metrics) -> Table:
    truth = metrics.bone_lengths["ground_truth"]
    rows = [["ground truth (SCoRE)"] + [f"{fmt(truth[b].mean_mm)} ± {fmt(truth[b].sd_mm)}" if b in truth else "–"
                                        for b in experiment1.ARM_BONES] + [""]]
    for stream, table in metrics.bone_lengths.items():
        if stream == "ground_truth":
            continue
        errors = metrics.limb_length_errors_mm[stream]
        rows.append([stream] + [f"{fmt(table[b].mean_mm)} ± {fmt(table[b].sd_mm)}" for b in experiment1.ARM_BONES]
                    + [", ".join(f"{b} {e:+.0f}" for b, e in errors.items() if b in experiment1.ARM_BONES)])
    return Table(["stream"] + [f"{b} mean ± SD (mm)" for b in experiment1.ARM_BONES] + ["length error vs truth (mm)"], rows)


def _simulated_blocks(sim: SimulatedMetrics, heading: str) -> List[Block]:
    events = ", ".join(f"{k} {v}" for k, v in sim.events_frames.items())
    blocks = [
        Heading(2, heading),
        Paragraph(f"SIMULATED. Clean motion: {sim.source}; {sim.frames} frames. Frames hit by each failure "
              f"mode: {events}."),
        _table1(sim.streams, experiment1.ARM_JOINTS),
    ]
    rows = []
    for stream, table in sim.experiment2.items():
        by_reference = (table.torso, table.torso_hidden_frames, table.head, table.head_hidden_frames)
        rows.append([stream] + [fmt(group.correct_percent) for shares in by_reference
                                for group in (shares.hands, shares.elbows)])
    blocks.append(Table(["stream (SIMULATED)", "torso: hands %", "torso: elbows %", "hidden frames, torso: hands %",
                             "hidden frames, torso: elbows %", "head: hands %", "head: elbows %",
                             "hidden frames, head: hands %", "hidden frames, head: elbows %"], rows))
    if sim.flips is not None:
        blocks += _flip_blocks(sim.flips)
    return blocks


def _flip_blocks(case: FlipCase) -> List[Block]:
    return [
        Heading(3, "SIMULATED whole-body flips"),
        Paragraph(f"The clean motion ({case.source}) with its left and right labels exchanged on the whole "
                  f"body over {case.spans} one-second stretches ({case.frames} frames), nothing else spoiled "
                  "(evaluation/flips.py). Over the flipped frames: the left wrist on the performer's left, and "
                  "the arm joints' mean error against the clean motion; over the whole motion, the joint-frames "
                  "flagged swap_repaired."),
        Table(["stream (SIMULATED)", "left wrist on the left %", "arm error (cm)", "swap_repaired joint-frames"],
              [[name, fmt(case.left_wrist_on_left_percent[name]), fmt(case.arm_error_cm[name]),
                str(case.swap_repaired_joints.get(name, "–"))] for name in case.left_wrist_on_left_percent]),
    ]


def synthetic_blocks(sim: SimulatedMetrics, title: str) -> List[Block]:
    """The report of the simulator on the synthetic performer alone."""
    return ([Heading(1, title)] + _simulated_blocks(sim, "SIMULATED tracker failures on a synthetic performer")
            + [Figure(sim.figure, "SIMULATED: camera distance of the left hand.")])


def aggregate_blocks(metrics: AggregateMetrics) -> List[Block]:
    blocks = [
        Heading(1, "kinfilter evaluation: all paired KERAAL trials"),
        Paragraph("Trials: " + ", ".join(metrics.trials) + ". Errors pooled over every compared frame of every "
              "trial; each trial has its own report in its subfolder."),
        Heading(2, "Goals of the defaults against the tracker"),
        Table(["goal", "target", "measured", "status"],
         [[g.goal, g.target, fmt(g.measured, 2), g.status] for g in metrics.stage_goals]),
        Heading(2, "Goals (pooled)"),
        _goal_table(metrics.goals),
        Heading(2, "Experiment 1, pooled (Table 1 analogue)"),
        _table1(metrics.streams, experiment1.ARM_JOINTS),
        Paragraph(_placement_sentence(metrics.streams)),
    ]
    for trial, data in metrics.per_trial.items():
        blocks += [Heading(2, f"Trial {trial}"), ablation.table(data.ablation, experiment1.ARM_JOINTS),
                   _table1(data.streams, experiment1.ARM_JOINTS), _goal_table(data.goals)]
    blocks += [Heading(2, "Experiment 2 (paired, torso reference), pooled"),
               Table(["stream", "hands correct (%)"],
                [[s, fmt(v.hands.correct_percent)] for s, v in metrics.experiment2.streams.items()])]
    if metrics.simulated_cmu is not None:
        blocks += _simulated_blocks(metrics.simulated_cmu, "SIMULATED tracker failures on the CMU walk")
        blocks.append(Figure(metrics.simulated_cmu.figure, "SIMULATED: camera distance of the far hand."))
    return blocks
