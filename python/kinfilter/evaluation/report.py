"""Runs the evaluation on paired trials and writes ``metrics.json``, ``report.md`` and
``report.html`` with the tables and PNG plots (Sec. 5: Tables 1-4, Figs. 6-8): the entry point
over metrics.py (the result objects), aggregate.py (pooling, goals), figures.py, blocks.py (the
report's content) and render.py."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from typing import Callable, List, Optional, Tuple

from kinfilter.evaluation import ablation, experiment1, experiment2, flips, simulate
from kinfilter.evaluation.aggregate import aggregate, goals
from kinfilter.evaluation.blocks import aggregate_blocks, synthetic_blocks, trial_blocks
from kinfilter.evaluation.figures import camera_distance_figure, trial_figures
from kinfilter.evaluation.metrics import AggregateMetrics, SimulatedMetrics, TrialMetrics
from kinfilter.evaluation.render import write_report
from kinfilter.formats import read

Progress = Callable[[str], None]


def _quiet(message: str) -> None:
    """The progress sink that drops every message."""


# ---------------------------------------------------------------- running the trials


def trial_name(kinect_path: Path) -> str:
    """The KERAAL trial name of a Kinect file (G3-Kinect-CTK-P1T1-... -> CTK-P1T1-...)."""
    return re.sub(r"^G\d+-Kinect-", "", Path(kinect_path).stem)


def paired_trials(folder: Path) -> List[Tuple[Path, Path]]:
    """(Kinect, Vicon) file pairs of a folder, matched by name (…-Kinect-X ↔ …-Vicon-X)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"folder: expected a directory of paired KERAAL trials, got {str(folder)!r}")
    pairs = []
    for kinect in sorted(folder.glob("*-Kinect-*.txt")):
        vicon = kinect.with_name(kinect.name.replace("-Kinect-", "-Vicon-"))
        if vicon.is_file():
            pairs.append((kinect, vicon))
    if not pairs:
        raise ValueError(f"folder: no '*-Kinect-*.txt' file with its '*-Vicon-*.txt' pair in {str(folder)!r}")
    return pairs


def evaluate_trial(kinect_path: Path, vicon_path: Path, out_dir: Path, progress: Progress = _quiet,
                   title: Optional[str] = None) -> TrialMetrics:
    """Experiment 1, Experiment 2 and the simulated failures of one paired trial; writes the
    three report files and the plots into ``out_dir`` and returns the metrics."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    name = trial_name(kinect_path)
    progress(f"[{name}] reading {Path(kinect_path).name} and {Path(vicon_path).name}")
    tracker = read(kinect_path, format="keraal_kinect")
    targets = read(vicon_path, format="keraal_vicon")
    result = experiment1.run(tracker, targets, progress=lambda m: progress(f"[{name}] {m}"))
    progress(f"[{name}] experiment 2 (paired, torso reference)")
    paired = experiment2.run_paired(result)
    progress(f"[{name}] simulated tracker failures on this trial's ground truth")
    trial = simulate.simulate(simulate.keraal_clean(result), source=f"KERAAL {name}: SCoRE joint centres")
    simulated, simulated_streams = simulate.evaluate(trial, lambda m: progress(f"[{name}] simulated {m}"))
    metrics = TrialMetrics(name, Path(kinect_path).name, Path(vicon_path).name, result.metrics, paired, simulated,
                           goals(result.metrics.streams, result.metrics.bone_lengths, paired.streams),
                           ablation.rows(result.metrics))
    progress(f"[{name}] plots and report")
    figures = trial_figures(result, name, trial, simulated_streams, out_dir)
    write_report(out_dir, metrics, trial_blocks(metrics, figures, title or f"kinfilter evaluation: KERAAL {name}"))
    return metrics


def evaluate_simulated_bvh(bvh_path: Path, out_dir: Path, progress: Progress = _quiet) -> SimulatedMetrics:
    """The failure simulator on a clean BVH walk (CMU): every stream against the clean motion."""
    trial = simulate.simulate(simulate.cmu_clean(read(bvh_path, format="bvh")),
                              source=f"CMU BVH {Path(bvh_path).name}, seen from the side")
    metrics, streams = simulate.evaluate(trial, lambda m: progress(f"[simulated {Path(bvh_path).name}] {m}"))
    figure = camera_distance_figure(Path(out_dir) / "fig8_simulated_cmu_hand.png", trial, streams,
                                    "SIMULATED (CMU walk, side view): camera distance of the left (far) hand")
    progress(f"[simulated {Path(bvh_path).name}] the whole-body flip's case")
    return dataclasses.replace(metrics, figure=figure.name, flips=flips.run(trial.clean, trial.source))


def evaluate_synthetic(out_dir: Path, progress: Progress = _quiet, title: str = "") -> SimulatedMetrics:
    """The failure simulator on the project's own synthetic performer (no recording needed):
    every stream against the clean motion; writes the report files and the plot into ``out_dir``."""
    source = "the synthetic performer (evaluation/simulate.py's synthetic_clean), seen from the front"
    trial = simulate.simulate(simulate.synthetic_clean(), source=source)
    metrics, streams = simulate.evaluate(trial, lambda m: progress(f"[simulated] {m}"))
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    figure = camera_distance_figure(out_dir / "fig8_simulated_hand.png", trial, streams,
                                    "SIMULATED (synthetic performer): camera distance of the left hand")
    metrics = dataclasses.replace(metrics, figure=figure.name)
    write_report(out_dir, metrics, synthetic_blocks(metrics, title or "kinfilter evaluation: a simulated tracker"))
    return metrics


def evaluate_folder(folder: Path, out_dir: Path, bvh_path: Optional[Path] = None,
                    progress: Progress = _quiet) -> AggregateMetrics:
    """Every paired trial of a folder (each into its own subfolder of ``out_dir``) and the
    aggregate over them (pooled over frames) into ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    trials = [evaluate_trial(k, v, out_dir / trial_name(k), progress) for k, v in paired_trials(folder)]
    metrics = aggregate(trials)
    if bvh_path is not None:
        metrics = dataclasses.replace(metrics, simulated_cmu=evaluate_simulated_bvh(bvh_path, out_dir, progress))
    write_report(out_dir, metrics, aggregate_blocks(metrics))
    return metrics
