"""Command line: ``kinfilter filter | calibrate | demo | data | config | eval keraal | eval all | eval uiprmd | view |
capture | live | bench``."""

from __future__ import annotations

import argparse
import contextlib
import shutil
import sys
from importlib import metadata
from pathlib import Path
from typing import List, Optional, Sequence

from kinfilter import bench, cli_capture, cli_filter, cli_live
from kinfilter.cli_common import in_flags, progress
from kinfilter._core import CaptureError
from kinfilter.datasets import DatasetError

DEMO_TRIAL = "CTK"  # the KERAAL trial kinfilter demo evaluates
LISTED_FILES = 20  # kinfilter data names each file of a dataset of at most this many, else counts them


@contextlib.contextmanager
def _report_folder_of_run(out: str):
    """The report folder of an evaluation run; a run that fails removes it if the run made it,
    so that no empty or half-written folder passes for a report."""
    folder = Path(out)
    existed = folder.exists()
    try:
        yield folder
    except BaseException:
        if not existed and folder.is_dir():
            shutil.rmtree(folder)
        raise


class _TrialBar:
    """A progress bar over an evaluation's trials, driven by its progress messages: a message
    naming a trial it has not seen (``[CTK-P1T1-...] reading ...``) starts the next one."""

    def __init__(self, total: int) -> None:
        from tqdm import tqdm

        self._bar = tqdm(total=total, unit="trial", file=sys.stderr, disable=None)
        self._trials: List[str] = []

    def __call__(self, message: str) -> None:
        trial = message[1:message.index("]")] if message.startswith("[") and "]" in message else ""
        if trial and trial not in self._trials:
            if self._trials:
                self._bar.update(1)
            self._trials.append(trial)
        self._bar.set_postfix_str(message[:60], refresh=True)
        if self._bar.disable:
            progress(message)

    def close(self) -> None:
        if self._trials:
            self._bar.update(1)
        self._bar.close()


def _print_table1(streams, goals) -> None:
    """Table 1 of a trial's or the pooled errors (stream -> joint -> JointError) and the goals."""
    from kinfilter.evaluation import experiment1

    joints = [j for j in experiment1.ARM_JOINTS if j in streams["raw"]]
    print(f"{'position error, cm (mean ± SD)':24s}" + "".join(f"{j:>15s}" for j in joints))
    for stream, table in streams.items():
        cells = "".join(f"{table[j].mean_cm:>8.1f} ± {table[j].sd_cm:<4.1f}" for j in joints)
        print(f"{stream:24s}{cells}")
    for goal in goals:
        measured = "–" if goal.measured is None else f"{goal.measured:.2f}"
        print(f"goal: {goal.goal}: {measured} ({goal.target}): {goal.status}")


def _calibrate(args: argparse.Namespace) -> int:
    from kinfilter.config import Config
    from kinfilter.performer import calibrate

    learned = calibrate(args.recording, args.out, args.profile, None if args.config is None else Config.load(args.config),
                        body_id=args.body)
    print(f"{args.recording} -> {args.out} ({learned.profile.name}, height {learned.height.height_m:.3f} m "
          f"from {learned.height.source})")
    return 0


def _demo(args: argparse.Namespace) -> int:
    from kinfilter import datasets
    from kinfilter.evaluation import ablation
    from kinfilter.evaluation.report import evaluate_synthetic, evaluate_trial

    try:
        kinect, vicon = datasets.keraal("Kinect", DEMO_TRIAL), datasets.keraal("Vicon", DEMO_TRIAL)
    except datasets.DatasetError:
        print(f"kinfilter demo: the KERAAL {DEMO_TRIAL} recording is not on this machine and could not be downloaded, "
              f"so the demo runs on a simulated tracker; get the real one with `kinfilter data --fetch`, "
              f"or set ${datasets.DATA_ENV} to a folder that holds keraal/")
        with _report_folder_of_run(args.out) as out:
            metrics = evaluate_synthetic(out, progress, title="kinfilter demo: a simulated tracker")
        print(f"SIMULATED: {metrics.source}, {metrics.frames} frames")
        _print_table1(metrics.streams, [])
    else:
        with _report_folder_of_run(args.out) as out:
            metrics = evaluate_trial(kinect, vicon, out, progress,
                                     title=f"kinfilter demo: Experiment 1 on the KERAAL {DEMO_TRIAL} trial")
        alignment = metrics.experiment1.alignment
        print(f"KERAAL {metrics.trial}: Kinect v2 against SCoRE joint centres of the ART targets "
              f"(alignment residual {alignment.residual_m * 100:.1f} cm, shift {alignment.shift_s * 1e3:.0f} ms)")
        # The goals the defaults are held to (docs/evaluation.md, "The goals of the defaults") that one trial measures.
        stage_goals = ablation.goals({metrics.trial: metrics.ablation},
                                     {metrics.trial: metrics.experiment1.limb_length_errors_mm})
        _print_table1(metrics.experiment1.streams, [g for g in stage_goals if g.measured is not None])
    print(f"report: {Path(args.out).resolve() / 'report.html'}")
    return 0


def _data(args: argparse.Namespace) -> int:
    from kinfilter import datasets

    if args.fetch:
        datasets.fetch(None if args.into is None else Path(args.into), print)
        return 0
    if args.into is not None:
        raise ValueError("--into: only with --fetch")
    for dataset in datasets.SOURCES:
        names = [name for name in datasets.FILES if name.startswith(dataset + "/")]
        found = {name: datasets.where(name) for name in names}
        if len(names) > LISTED_FILES:  # UI-PRMD's hundreds of repetitions: one line
            print(f"{dataset}/: {len(names)} files, {sum(p is not None for p in found.values())} of them on this "
                  f"machine{' (kinfilter data --fetch downloads the others)' if None in found.values() else ''}")
            continue
        for name, where in found.items():
            print(f"{name}: {where or 'not on this machine (kinfilter data --fetch downloads it)'}")
    for dataset, source in datasets.SOURCES.items():
        print(f"{dataset}: {source.credit}; {source.licence}; github.com/{source.repository} at {source.commit[:7]}")
    return 0


def _eval_keraal(args: argparse.Namespace) -> int:
    from kinfilter.evaluation.report import evaluate_trial

    with _report_folder_of_run(args.out) as out:
        metrics = evaluate_trial(Path(args.kinect), Path(args.vicon), out, progress)
    _print_table1(metrics.experiment1.streams, metrics.goals)
    print(f"report: {Path(args.out).resolve() / 'report.html'}")
    return 0


def _eval_all(args: argparse.Namespace) -> int:
    from kinfilter.evaluation.report import evaluate_folder, paired_trials

    bar = _TrialBar(len(paired_trials(Path(args.folder))) + (args.bvh is not None))
    try:
        with _report_folder_of_run(args.out) as out:
            metrics = evaluate_folder(Path(args.folder), out, None if args.bvh is None else Path(args.bvh), bar)
    finally:
        bar.close()
    _print_table1(metrics.streams, metrics.goals)
    print(f"report: {Path(args.out).resolve() / 'report.html'}")
    return 0


def _eval_uiprmd(args: argparse.Namespace) -> int:
    from kinfilter.evaluation.metrics import ARM_JOINTS
    from kinfilter.evaluation.uiprmd_report import evaluate_folder, selection

    bar = _TrialBar(len(selection(Path(args.folder), args.subjects, args.exercises)[1]))
    try:
        with _report_folder_of_run(args.out) as out:
            metrics = evaluate_folder(Path(args.folder), out, args.subjects, args.exercises, bar)
    finally:
        bar.close()
    overall = metrics.overall
    print(f"UI-PRMD: {metrics.pairs_evaluated} pairs evaluated, {len(metrics.rejected)} left out, "
          f"{metrics.runtime_s:.0f} s")
    print(f"{'mean error, mm':16s}" + "".join(f"{j:>14s}" for j in ARM_JOINTS))
    for label, errors in (("raw", overall.raw_error_m), ("filtered", overall.filtered_error_m)):
        print(f"{label:16s}" + "".join(f"{errors[j] * 1e3:>14.1f}" for j in ARM_JOINTS))
    print(f"{'filtered / raw':16s}" + "".join(f"{overall.ratio[j]:>14.2f}" for j in ARM_JOINTS))
    print(f"arm joints {overall.arm_ratio:.2f}, each pair's worst arm joint {overall.worst_joint_ratio:.2f}, "
          f"jitter {overall.jitter_ratio:.2f} (filtered / raw)")
    print(f"report: {Path(args.out).resolve() / 'report.html'}")
    return 0


def _two_digit_numbers(text: str):
    """An argparse type: comma-separated numbers as UI-PRMD's file names write them (2 -> "02")."""
    try:
        numbers = [int(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers such as 2,3, got {text!r}") from None
    if any(not 1 <= n <= 99 for n in numbers):
        raise argparse.ArgumentTypeError(f"expected numbers from 1 to 99, got {text!r}")
    return tuple(f"{n:02d}" for n in numbers)


def _view(args: argparse.Namespace) -> int:
    from kinfilter.view import view_recording

    saved = view_recording(args.recording, filtered=args.filtered, shapes=args.shapes, save=args.save, body_id=args.body)
    print(f"saved {saved}: open it with `rerun {saved}`" if saved else "sent to the Rerun viewer")
    return 0


def _config(args: argparse.Namespace) -> int:
    from kinfilter.config import Config

    config = Config() if args.file is None else Config.load(args.file)
    print(config.to_toml() if args.toml else config, end="" if args.toml else "\n")
    return 0


class _OneLineErrors(argparse.ArgumentParser):
    """Argument errors as one line (``kinfilter capture record: argument --frames: ...``) with
    exit status 2, as CaptureError's; subcommands' parsers are of the same class."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message}\n")


def _report_folder(text: str) -> str:
    if Path(text).exists() and not Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"expected a folder for the report, got the file {text!r}")
    return text


def command_line() -> argparse.ArgumentParser:
    """The ``kinfilter`` command's parser, every subcommand's arguments included."""
    parser = _OneLineErrors(prog="kinfilter", description="Skeleton-tracker recordings made physically possible: "
                            "filter them, evaluate against ground truth, capture and filter live. "
                            "`kinfilter COMMAND --help` tells each command's arguments.")
    parser.add_argument("--version", action="version", version=f"kinfilter {metadata.version('kinfilter')}")
    commands = parser.add_subparsers(dest="command", required=True)
    cli_filter.add_command(commands)
    calibration = commands.add_parser("calibrate", help="learn a performer from a recording, for C++ load_performer")
    calibration.add_argument("recording", help="a tracker recording kinfilter.read reads")
    calibration.add_argument("--out", required=True, help="the performer file to write (TOML)")
    calibration.add_argument("--profile", help="skeleton profile when the input does not say")
    calibration.add_argument("--config", help="a TOML configuration (kinfilter config --toml writes one to edit)")
    cli_filter.add_body_option(calibration, "calibrate")
    calibration.set_defaults(run=_calibrate)
    demo = commands.add_parser("demo", help="Experiment 1 on a KERAAL trial (else on a simulated tracker), with its report")
    demo.add_argument("--out", default="kinfilter-demo-report", type=_report_folder,
                      help="report folder (default: %(default)s)")
    demo.set_defaults(run=_demo)
    data = commands.add_parser("data", help="the recordings the demo, evaluation and tests read: where, whose, licence")
    data.add_argument("--fetch", action="store_true", help="download those not on this machine (pinned, checked by SHA-256)")
    data.add_argument("--into", metavar="FOLDER", help="lay them into this folder instead of the cache")
    data.set_defaults(run=_data)
    config = commands.add_parser("config", help="print the configuration: every knob, its unit and meaning")
    config.add_argument("file", nargs="?", help="a TOML configuration to read (default: the defaults)")
    config.add_argument("--toml", action="store_true", help="print it as TOML, to edit and load back")
    config.set_defaults(run=_config)
    evaluation = commands.add_parser("eval", help="evaluate against paired ground truth (Sec. 5)")
    kinds = evaluation.add_subparsers(dest="kind", required=True)
    keraal = kinds.add_parser("keraal", help="one KERAAL trial: Kinect v2 file and its Vicon/ART file")
    keraal.add_argument("kinect", help="G3-Kinect-...txt")
    keraal.add_argument("vicon", help="G3-Vicon-...txt")
    keraal.add_argument("--out", required=True, type=_report_folder, help="report folder")
    keraal.set_defaults(run=_eval_keraal)
    every = kinds.add_parser("all", help="every paired KERAAL trial of a folder, and their aggregate")
    every.add_argument("folder", help="folder with G3-Kinect-*.txt and G3-Vicon-*.txt pairs")
    every.add_argument("--out", required=True, type=_report_folder, help="report folder")
    every.add_argument("--bvh", help="also simulate tracker failures on this clean BVH walk (CMU)")
    every.set_defaults(run=_eval_all)
    uiprmd = kinds.add_parser("uiprmd", help="UI-PRMD's Kinect v2 repetitions against SCoRE centres of its Vicon markers")
    uiprmd.add_argument("folder", help="a folder laid out as UI-PRMD's: Kinect/Positions, Kinect/Angles, Vicon/Positions")
    uiprmd.add_argument("--out", required=True, type=_report_folder, help="report folder")
    uiprmd.add_argument("--subjects", type=_two_digit_numbers, help="only these subjects, e.g. 2,3 (default: all)")
    uiprmd.add_argument("--exercises", type=_two_digit_numbers, help="only these exercises, e.g. 1 (default: all)")
    uiprmd.set_defaults(run=_eval_uiprmd)
    view = commands.add_parser("view", help="raw (and filtered) skeletons of a recording in the Rerun viewer")
    view.add_argument("recording", help="a tracker recording kinfilter.read reads")
    view.add_argument("--filtered", action="store_true", help="also filter it and show both")
    view.add_argument("--shapes", action="store_true", help="with the filtered poses' self-collision shapes")
    view.add_argument("--save", metavar="OUT.rrd", help="write a .rrd file instead of opening a viewer")
    cli_filter.add_body_option(view, "show")
    view.set_defaults(run=_view)
    cli_capture.add_command(commands)
    cli_live.add_command(commands)
    bench.add_command(commands)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = command_line().parse_args(argv)
    try:
        return args.run(args)
    except (CaptureError, DatasetError) as error:
        print(f"kinfilter: {in_flags(str(error))}", file=sys.stderr)
        return 2
    except (ValueError, KeyError, ImportError, OSError) as error:
        print(f"kinfilter: error: {in_flags(str(error))}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
