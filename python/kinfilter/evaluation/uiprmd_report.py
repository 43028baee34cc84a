"""``kinfilter eval uiprmd``: the default filter on a UI-PRMD folder, subject by subject (the
SCoRE fit pools a subject's repetitions), and its report (``metrics.json``, ``report.md``,
``report.html``) through render.py."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from kinfilter.evaluation.blocks import fmt  # the reports' one way to write a figure
from kinfilter.evaluation.metrics import ARM_BONES, ARM_JOINTS
from kinfilter.evaluation.render import Block, Heading, Paragraph, Table, write_report
from kinfilter.evaluation.uiprmd import (Pair, PairMetrics, Summary, UiprmdMetrics, evaluate_pair, grouped, pairs,
                                         summary)
from kinfilter.evaluation.uiprmd_truth import subject_truth
from kinfilter.formats import read

Progress = Callable[[str], None]
_MM_PER_M = 1000.0


def selection(folder: Path, subjects: Optional[Sequence[str]] = None, exercises: Optional[Sequence[str]] = None
              ) -> Tuple[List[Pair], List[Pair], Dict[str, str]]:
    """The subjects' pairs (their truth pools them all), those of them of the exercises (the
    evaluated ones), and the chosen repetitions left out for want of a Vicon file (name -> why)."""
    found, unpaired = pairs(folder, subjects)
    chosen = [p for p in found if exercises is None or p.exercise in exercises]
    if not chosen:
        raise ValueError(f"exercises: no pair of exercises {list(exercises)} in {str(folder)!r}")
    return found, chosen, {name: why for name, why in unpaired.items()
                           if exercises is None or _exercise_of(name) in exercises}


def _exercise_of(name: str) -> str:
    return name[1:3]  # mXX_sYY_eZZ


def evaluate_folder(folder: Path, out_dir: Path, subjects: Optional[Sequence[str]] = None,
                    exercises: Optional[Sequence[str]] = None,
                    progress: Progress = lambda message: None) -> UiprmdMetrics:
    """Every Kinect/Vicon pair of the folder's chosen subjects and exercises; writes the report
    into ``out_dir`` and returns its metrics. Each pair's progress messages start ``[mXX_sYY_eZZ]``."""
    start = time.perf_counter()
    found, chosen, rejected = selection(folder, subjects, exercises)
    per_pair: Dict[str, PairMetrics] = {}
    residuals, frames = {}, {}
    for subject in sorted({p.subject for p in chosen}):
        # The fit pools every repetition of the subject, also those of exercises left out:
        # one marker set-up, and the more of the joints' range, the better their centres.
        of_subject = [p for p in found if p.subject == subject]
        progress(f"subject {subject}: SCoRE joint centres from {len(of_subject)} Vicon files")
        truth = subject_truth({p.name: read(p.vicon, format="uiprmd_vicon") for p in of_subject})
        residuals[subject] = {j: r * _MM_PER_M for j, r in truth.residuals_m.items()}
        frames[subject] = truth.frames
        for pair in (p for p in chosen if p.subject == subject):
            progress(f"[{pair.name}] aligning and filtering")
            metrics, why = evaluate_pair(pair, read(pair.kinect, format="uiprmd"), truth)
            if metrics is None:
                rejected[pair.name] = why
            else:
                per_pair[pair.name] = metrics
    if not per_pair:
        raise ValueError(f"folder: every pair was rejected: {rejected}")
    result = UiprmdMetrics(
        str(folder), len(per_pair), dict(sorted(rejected.items())), residuals, frames, summary(list(per_pair.values())),
        grouped(per_pair, lambda p: p.subject), grouped(per_pair, lambda p: p.exercise), per_pair,
        time.perf_counter() - start)
    write_report(out_dir, result, blocks(result))
    return result


def _ratios_table(label: str, groups: Dict[str, Summary]) -> Table:
    header = [label, "pairs"] + [f"{j} ratio" for j in ARM_JOINTS] + ["arm ratio", "worst joint ratio", "jitter ratio"]
    rows = [[name, s.pairs] + [fmt(s.ratio[j], 2) for j in ARM_JOINTS]
            + [fmt(s.arm_ratio, 2), fmt(s.worst_joint_ratio, 2), fmt(s.jitter_ratio, 2)]
            for name, s in groups.items()]
    return Table(header, rows)


def blocks(metrics: UiprmdMetrics) -> List[Block]:
    overall = metrics.overall
    out: List[Block] = [
        Heading(1, "kinfilter evaluation: UI-PRMD, Kinect v2 against Vicon joint centres"),
        Paragraph(f"{metrics.pairs_evaluated} repetition pairs evaluated, {len(metrics.rejected)} left out, from "
                  f"{metrics.folder}; {metrics.runtime_s:.0f} s. The default filter (lengths learned online) on each "
                  "Kinect repetition; truth: SCoRE shoulder and elbow centres pooled over each subject's "
                  "repetitions, wrists the midpoint of their two markers, resampled to the Kinect's times after a "
                  "rigid fit and a time shift on the raw arm joints. A ratio is filtered over raw: each arm joint's "
                  "mean error over the pairs, each pair's worst arm joint averaged over the pairs, and the jitter "
                  "(the mean second difference from frame to frame)."),
        Heading(2, "Per joint, all pairs"),
        Table(["joint", "raw mean error (mm)", "filtered mean error (mm)", "filtered / raw"],
              [[j, fmt(overall.raw_error_m[j] * _MM_PER_M), fmt(overall.filtered_error_m[j] * _MM_PER_M),
                fmt(overall.ratio[j], 2)] for j in ARM_JOINTS]),
        Paragraph(f"All arm joints: {overall.arm_ratio:.2f} of raw; each pair's worst arm joint, averaged over the "
                  f"pairs: {overall.worst_joint_ratio:.2f}; jitter: {overall.jitter_ratio:.2f} of raw."),
        Heading(2, "Per subject"),
        _ratios_table("subject", metrics.per_subject),
        Heading(2, "Per exercise"),
        _ratios_table("exercise", metrics.per_exercise),
        Heading(2, "Arm bones: learned by the filter and between the Vicon centres (mm, means over the pairs)"),
        Table(["subject"] + [f"{b} learned / Vicon" for b in ARM_BONES],
              [[name] + [f"{fmt(s.learned_bone_m[b] * _MM_PER_M, 0)} / {fmt(s.truth_bone_m[b] * _MM_PER_M, 0)}"
                         for b in ARM_BONES] for name, s in metrics.per_subject.items()]),
        Heading(2, "SCoRE residuals (mm)"),
        Paragraph("The RMS distance between the two segments' estimates of each centre, over the subject's pooled "
                  "Vicon frames; the shoulder's moves with the shoulder blade, which no marker of the upper arm "
                  "follows."),
        Table(["subject", "Vicon frames"] + list(next(iter(metrics.score_residuals_mm.values()))),
              [[subject, metrics.score_frames[subject]] + [fmt(r) for r in residuals.values()]
               for subject, residuals in metrics.score_residuals_mm.items()]),
    ]
    if metrics.rejected:
        out += [Heading(2, "Pairs left out"), Table(["pair", "why"], [[n, w] for n, w in metrics.rejected.items()])]
    return out

