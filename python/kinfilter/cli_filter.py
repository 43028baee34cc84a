"""``kinfilter filter``: recordings (files, or folders of them) filtered and saved, one job per
file, in worker processes for ``--jobs`` > 1."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

from kinfilter.cli_common import in_flags


@dataclasses.dataclass(frozen=True)
class _Job:
    """One recording to filter, with everything a worker process needs (all picklable)."""

    source: Path
    target: Path
    output_format: str
    input_format: Optional[str]
    profile: Optional[str]
    config_path: Optional[Path]
    output_rate_hz: Optional[float]
    unit_m: Optional[float]
    body_id: Optional[int]
    view: bool = False


def _filter_file(job: _Job) -> Tuple[str, str, str]:
    """Reads, filters and writes one recording; ("ok" | "error", message, note). Runs in a worker
    process for --jobs > 1, so it returns its failure as text instead of raising. A file of several
    bodies, with no --body, goes through kinfilter.MultiFilter.filter_sequence (a filter per body
    id, retired and restarted by its rules) and gives one output per id:
    ``<target>.body<ID>.<format>``."""
    import kinfilter
    from kinfilter.formats import body_path, read_bodies, several_bodies
    from kinfilter.multi import interleave

    several = job.body_id is None and bool(several_bodies(job.source, job.input_format))
    try:
        config = kinfilter.Config() if job.config_path is None else kinfilter.Config.load(job.config_path)
        if job.output_rate_hz is not None:
            config = dataclasses.replace(config, output_rate_hz=job.output_rate_hz)
        if several:
            recordings = read_bodies(job.source, job.input_format)
        else:
            recordings = {None: kinfilter.read(job.source, job.input_format, unit_m=job.unit_m, body_id=job.body_id)}
        first = next(iter(recordings.values()))
        profile = first.profile_for(job.profile)
        if several:
            trajectories = kinfilter.MultiFilter(profile, config).filter_sequence(*interleave(recordings))
            targets = {body: body_path(job.target, body) for body in trajectories}
        else:
            trajectories = {None: kinfilter.Filter(profile, config).filter_sequence(
                first.positions_m, first.confidence, first.timestamps_s)}
            targets = {None: job.target}
    except (ValueError, KeyError, OSError, ImportError, RuntimeError) as error:  # RuntimeError: the C++ core's
        return "error", _naming(job.source, error), ""
    done = []
    try:
        for body, trajectory in trajectories.items():
            target = targets[body]
            kinfilter.write(target, trajectory, profile, job.output_format)
            if job.view:  # beside the output, as kinfilter view --filtered --save lays it out
                from kinfilter.view import log_recording

                target = target.with_suffix(".rrd")
                log_recording(dataclasses.replace(recordings[body], profile=profile), trajectory,
                              f"kinfilter filter {job.source.name}", save=target)
            done.append(f"{job.source} -> {targets[body]} ({len(trajectory.timestamps_s)} frames, {profile})")
    except (ValueError, KeyError, OSError, ImportError, RuntimeError) as error:  # writing: the output is at fault
        return "error", _naming(target, error), ""
    return "ok", "; ".join(done), first.note


def _naming(path: Path, error: Exception) -> str:
    """The error's message, in the command line's words, naming ``path`` (the input while reading
    and filtering, the output while writing) unless it does already."""
    message = str(error.args[0]) if isinstance(error, KeyError) and error.args else str(error)
    return in_flags(message if str(path) in message else f"{str(path)!r}: {message}")


def _recordings(inputs: Sequence[str]) -> Tuple[List[Path], bool]:
    """The files to filter (a folder's files, sorted, hidden ones left out), and whether the
    input was more than one file (then the output is a folder)."""
    files: List[Path] = []
    batch = len(inputs) > 1
    for text in inputs:
        path = Path(text)
        if path.is_dir():
            batch = True
            files += sorted(p for p in path.iterdir() if p.is_file() and not p.name.startswith("."))
        else:
            files.append(path)  # a missing file is reported by its own job
    return files, batch


def _filter(args: argparse.Namespace) -> int:
    import kinfilter
    from kinfilter.formats import UNITS_M, output_format
    from kinfilter.formats.recording import check_profile_name

    if args.profile is not None:
        check_profile_name(args.profile, "--profile")  # once, before any file
    if args.config is not None:
        kinfilter.Config.load(args.config)  # a bad config fails once, before any file
    if args.output_rate is not None:  # Config validates the rate: a bad one fails once too
        dataclasses.replace(kinfilter.Config(), output_rate_hz=args.output_rate)
    unit_m = None if args.unit is None else UNITS_M.get(args.unit) or _positive_number(args.unit, "--unit")
    files, batch = _recordings(args.inputs)
    out = Path(args.out)
    if batch:
        if args.format is None:
            raise ValueError(f"--format: several recordings go into the folder {str(out)!r}; name their format "
                             f"(one of {list(kinfilter.OUTPUT_FORMATS)})")
        name = output_format(out, args.format)
        if out.exists() and not out.is_dir():
            raise ValueError(f"--out: expected a folder for several recordings, got the file {str(out)!r}")
        stems = [f.stem for f in files]
        twice = sorted({s for s in stems if stems.count(s) > 1})
        if twice:
            raise ValueError(f"--out: recordings {twice} would write the same output name; filter them apart")
        out.mkdir(parents=True, exist_ok=True)
        targets = [out / f"{f.stem}.{name}" for f in files]
    else:
        if out.is_dir():
            raise ValueError(f"--out: {str(out)!r} is a folder; one recording goes into a file (such as "
                             f"{str(out / files[0].with_suffix('.csv').name)!r}), several into a folder with --format")
        name = output_format(out, args.format)
        out.parent.mkdir(parents=True, exist_ok=True)  # as for several recordings
        targets = [out]
    jobs = [_Job(f, t, name, args.input_format, args.profile, None if args.config is None else Path(args.config),
                 args.output_rate, unit_m, args.body, args.view) for f, t in zip(files, targets)]
    failed = 0
    notes_told = {}  # note -> the file it was told for: a batch's files often share one
    notes_repeated = 0
    from tqdm import tqdm

    with tqdm(total=len(jobs), unit="file", file=sys.stderr, disable=None if batch else True) as bar:
        def report(result: Tuple[str, str, str]) -> None:
            nonlocal failed, notes_repeated
            status, message, note = result
            if status == "ok":
                bar.write(message, file=sys.stdout)
            else:
                failed += 1
                bar.write(f"kinfilter: error: {message}", file=sys.stderr)
            if note in notes_told:
                notes_repeated += 1
            elif note:
                notes_told[note] = message.split(" -> ")[0]
                bar.write(f"kinfilter: note: {notes_told[note]}: {in_flags(note)}", file=sys.stderr)
            bar.update(1)

        if args.jobs == 1 or len(jobs) == 1:
            for job in jobs:
                report(_filter_file(job))
        else:
            with ProcessPoolExecutor(max_workers=args.jobs) as pool:
                for result in pool.map(_filter_file, jobs):
                    report(result)
    if failed and batch:
        print(f"kinfilter: {failed} of {len(jobs)} recordings failed", file=sys.stderr)
    if notes_repeated:
        print(f"kinfilter: note: the same for {notes_repeated} more recording(s)", file=sys.stderr)
    return 2 if failed else 0


def _positive_number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        raise ValueError(f"{what}: expected a unit name or a positive length in metres, got {text!r}")
    return value


def _rate_hz(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a rate in Hz, got {text!r}") from None


def add_body_option(command, what: str) -> None:
    """``--body ID``: one body of an Azure Kinect file that holds several (``read(body_id=)``)."""
    command.add_argument("--body", type=int, metavar="ID", help=f"the body of an Azure Kinect file with several to {what}")


def add_command(commands) -> None:
    """``kinfilter filter IN... --out OUT [--format F] [--jobs N] ...``."""
    from kinfilter.cli_common import count_of
    from kinfilter.formats import FORMAT_NAMES, OUTPUT_FORMATS, UNITS_M

    command = commands.add_parser(
        "filter", help="filter recordings and save the physically valid poses",
        description="Filter recordings (files, or folders of them) and save the result: one output file for one "
                    "input, a folder of them (named after the inputs) for several.")
    command.add_argument("inputs", nargs="+", metavar="IN", help="recording files or folders of recordings")
    command.add_argument("--out", required=True, help="output file (one input) or folder (several)")
    command.add_argument("--format", choices=OUTPUT_FORMATS, help="output format (default: the --out suffix)")
    command.add_argument("--input-format", choices=FORMAT_NAMES,
                         help="the inputs' format when their content does not say (default: guessed)")
    command.add_argument("--profile", help="skeleton profile when the input does not say (kinfilter.profile_names())")
    command.add_argument("--config", help="a TOML configuration (kinfilter config --toml writes one to edit)")
    command.add_argument("--output-rate", type=_rate_hz, metavar="HZ",
                         help="resample the filtered poses to this rate (default: one pose per input frame)")
    command.add_argument("--unit", metavar="UNIT",
                         help=f"a BVH file's unit: one of {', '.join(UNITS_M)}, or its length in metres such as 0.0254 "
                              f"(default: from the skeleton's size)")
    add_body_option(command, "filter (default: each of them, into its own output)")
    command.add_argument("--view", action="store_true",
                         help="also save a Rerun recording of raw and filtered skeletons beside each output (.rrd)")
    command.add_argument("--jobs", type=count_of("process", "processes"), default=1, metavar="N", help="processes for several recordings")
    command.set_defaults(run=_filter)
