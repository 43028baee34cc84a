"""``kinfilter bench``: the cost of every stream the evaluation knows, and with a paired reference
its accuracy, in one process and one run.

Each stream (kinfilter's defaults, its placements and ablation stages, the C++ peers) is timed
frame by frame inside the C++ core (``_core.frame_times_ns``), so no Python call sits in the
figure; the streams take turns, one pass over the recording each per repeat, so that drift of
the machine's speed hits all alike. kinfilter's learner runs once over the recording in NumPy
before the core (as ``Filter.filter_sequence`` does); its cost is a figure a frame of its own,
counted in the frames a second. OpenSim's inverse kinematics of one arm joins them when its wheel
is installed (``evaluation.opensim_arm``), timed in Python around each solver call. With the recording's KERAAL reference beside it
(``G3-Vicon-...`` for ``G3-Kinect-...``), the same rows carry Experiment 1's accuracy, jitter and
lag (``evaluation.experiment1``, ``evaluation.ablation.rows``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from importlib import metadata
from pathlib import Path
from typing import Callable, Dict, List, Optional

SCHEMA = "kinfilter-bench/2"
REPEATS = 5
PERCENTILES = {"median": 50.0, "p90": 90.0, "p99": 99.0}
# OpenSim's inverse kinematics of one arm (evaluation.opensim_arm), when its wheel is installed.
OPENSIM_STREAM = "opensim_arm_ik"


def default_recordings() -> List[Path]:
    """The three KERAAL Kinect v2 trials, with their Vicon/ART files beside them for
    :func:`reference_of` (kinfilter.datasets finds or downloads both)."""
    from kinfilter import datasets

    for trial in datasets.KERAAL_TRIALS:
        datasets.keraal("Vicon", trial)  # found or fetched into the same folder, where reference_of looks
    return [datasets.keraal("Kinect", trial) for trial in datasets.KERAAL_TRIALS]


def reference_of(recording: Path) -> Optional[Path]:
    """The KERAAL reference file paired with a Kinect recording, if it is beside it."""
    if "-Kinect-" not in recording.name:
        return None
    paired = recording.with_name(recording.name.replace("-Kinect-", "-Vicon-"))
    return paired if paired.is_file() else None


def _timers(recording, streams) -> Dict[str, Callable[[], tuple]]:
    """name -> a function timing one pass: (per-frame core times ns, learner ns for the pass)."""
    import numpy as np

    from kinfilter import _core
    from kinfilter.config import Config
    from kinfilter.evaluation import peers
    from kinfilter.evaluation.streams import kinfilter_variants
    from kinfilter.learner import LimbLearner

    profile = _core.profile(recording.profile)
    p = np.ascontiguousarray(recording.positions_m)
    c = np.ascontiguousarray(recording.confidence)
    t = np.ascontiguousarray(recording.timestamps_s)
    timers = {}
    for name, (learn, placement, overrides) in kinfilter_variants().items():
        config = Config(**overrides, **({} if placement is None else {"placement": placement}))
        lengths = np.ascontiguousarray(streams[name].bone_lengths_m)
        core = _core.PoseFilter(profile, _core.BodyModel.from_lengths(lengths[0].tolist()), config.core())

        def run(core=core, lengths=lengths if learn else None, config=config):
            learner_ns = 0.0
            if lengths is not None:
                start = time.perf_counter_ns()
                LimbLearner(profile, config).learn(p, c)
                learner_ns = float(time.perf_counter_ns() - start)
            return _core.frame_times_ns(core, p, t, c, lengths), learner_ns

        timers[name] = run
    for name, peer in peers.PEERS.items():
        timers[name] = lambda f=peer.filter(p.shape[1]): (_core.frame_times_ns(f, p, t), 0.0)
    return timers


def _accuracy(metrics, names) -> Dict[str, dict]:
    """Each stream's accuracy entry of the JSON from a trial's ``experiment1.Experiment1Metrics``."""
    from kinfilter.evaluation import ablation, experiment1

    from kinfilter.evaluation import opensim_arm

    joints = [j for j in experiment1.ARM_JOINTS if j in metrics.streams["raw"]]
    # The joints every stream has its own figure for, OpenSim's one arm included.
    right_arm = [j for j in opensim_arm.ARM if j in joints]
    out = {}
    for name, row in ablation.rows(metrics, names).items():
        errors = metrics.streams[name]
        out[name] = {
            "arm_error_cm": float(sum(errors[j].mean_cm for j in joints) / len(joints)),
            "right_arm_error_cm": float(sum(errors[j].mean_cm for j in right_arm) / len(right_arm)),
            "error_ratio": row.mean_error_ratio,
            "worst_error_ratio": row.worst_error_ratio,
            "jitter_m_s2": metrics.jitter_acceleration_error_m_s2[name],
            "jitter_ratio": row.jitter_ratio,
            "lag_ms": row.lag_ms,
        }
    return out


def bench_recording(path: Path, repeats: int = REPEATS, progress: Callable[[str], None] = lambda m: None,
                    body_id: Optional[int] = None) -> dict:
    """One recording's entry of the JSON: every stream's cost, and its accuracy with a reference.
    ``body_id``: the body of an Azure Kinect file that holds several."""
    import numpy as np

    import kinfilter
    from kinfilter.evaluation import ablation, experiment1, opensim_arm
    from kinfilter.evaluation.streams import Stream, all_streams
    from kinfilter.formats import body_label

    recording = kinfilter.read(path, body_id=body_id)
    if recording.profile is None:
        raise ValueError(f"{str(path)!r}: expected a tracker recording with a skeleton profile, got none")
    label = body_label(path.name, body_id)
    progress(f"[{label}] filtering every stream once (their outputs, and a warm-up)")
    streams = all_streams(recording)
    timers = _timers(recording, streams)
    if opensim_arm.available() and set(opensim_arm.TORSO + opensim_arm.ARM) <= set(recording.joint_names):
        progress(f"[{label}] OpenSim: the right arm's inverse kinematics (a warm-up pass)")
        arm_ik = opensim_arm.ArmIK(recording)
        streams[OPENSIM_STREAM] = Stream(arm_ik.run()[0], None, opensim_arm.DESCRIPTION)
        timers[OPENSIM_STREAM] = lambda: (arm_ik.run()[1], 0.0)
    samples: Dict[str, list] = {name: [] for name in timers}
    learner_ns: Dict[str, list] = {name: [] for name in timers}
    for repeat in range(repeats):
        progress(f"[{label}] timing: repeat {repeat + 1} of {repeats}, {len(timers)} streams in turn")
        for name, run in timers.items():
            frame_ns, learning_ns = run()
            samples[name].extend(frame_ns)
            learner_ns[name].append(learning_ns)
    frames = len(recording.timestamps_s)
    out_streams = {}
    for name in timers:
        frame_us = np.asarray(samples[name]) / 1e3
        learner_us = float(np.median(learner_ns[name])) / 1e3 / frames
        out_streams[name] = {
            "description": streams[name].description,
            "frame_us": {key: float(np.percentile(frame_us, q)) for key, q in PERCENTILES.items()},
            "learner_us_per_frame": learner_us,
            "frames_per_s": float(1e6 / (frame_us.mean() + learner_us)),
        }
    default = out_streams[ablation.DEFAULT_STREAM]
    for entry in out_streams.values():
        ratio = {key: entry["frame_us"][key] / default["frame_us"][key] for key in PERCENTILES}
        ratio["frames_per_s"] = entry["frames_per_s"] / default["frames_per_s"]
        entry["ratio_to_default"] = ratio
        entry["accuracy"] = None
    reference = reference_of(path)
    if reference is not None:
        progress(f"[{label}] Experiment 1 against {reference.name}")
        metrics = experiment1.run(recording, kinfilter.read(reference), streams).metrics
        for name, accuracy in _accuracy(metrics, list(out_streams)).items():
            out_streams[name]["accuracy"] = accuracy
    return {"recording": path.name, "body_id": body_id, "profile": recording.profile, "frames": frames,
            "reference": None if reference is None else reference.name, "streams": out_streams}


def machine() -> dict:
    """What the figures were measured on."""
    model = next((line.split(":", 1)[1].strip() for line in _cpuinfo() if line.startswith("model name")),
                 platform.processor())
    return {"cpu": model, "cores": os.cpu_count(), "system": platform.platform(),
            "python": platform.python_version(), "kinfilter": metadata.version("kinfilter")}


def _cpuinfo() -> List[str]:
    try:
        return Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return []


def bench(paths: List[Path], repeats: int = REPEATS, progress: Callable[[str], None] = lambda m: None,
          body_id: Optional[int] = None) -> dict:
    """The harness's JSON document for these recordings: an entry for each, or, for an Azure
    Kinect file of several bodies, for each body (only ``body_id``'s, when given)."""
    from kinfilter.evaluation import ablation
    from kinfilter.formats import several_bodies

    if repeats < 1:
        raise ValueError(f"repeats: expected at least 1, got {repeats}")
    entries = []
    for path in paths:
        for body in (several_bodies(path) if body_id is None else []) or [body_id]:
            entries.append(bench_recording(path, repeats, progress, body))
    return {"schema": SCHEMA, "machine": machine(), "repeats": repeats, "default_stream": ablation.DEFAULT_STREAM,
            "recordings": entries}


def table(document: dict) -> str:
    """The terminal table: one block per recording, one row per stream."""
    from kinfilter.formats import body_label

    lines = []
    header = (f"{'stream':28s}{'median us':>10s}{'p90 us':>9s}{'p99 us':>9s}{'learn us':>9s}{'frames/s':>11s}"
              f"{'x default':>10s}{'arm cm':>8s}{'R arm cm':>9s}{'err x raw':>10s}{'jit x raw':>10s}{'lag ms':>8s}")
    for entry in document["recordings"]:
        reference = entry["reference"] or "no reference"
        title = body_label(entry["recording"], entry["body_id"])
        lines += [f"{title} ({entry['frames']} frames, {entry['profile']}; {reference})", header]
        for name, s in entry["streams"].items():
            cells = (f"{name:28s}{s['frame_us']['median']:>10.2f}{s['frame_us']['p90']:>9.2f}"
                     f"{s['frame_us']['p99']:>9.2f}{s['learner_us_per_frame']:>9.2f}{s['frames_per_s']:>11,.0f}"
                     f"{s['ratio_to_default']['median']:>10.3f}")
            a = s["accuracy"]
            if a is not None:
                cells += (f"{a['arm_error_cm']:>8.2f}{a['right_arm_error_cm']:>9.2f}{a['error_ratio']:>10.2f}{a['jitter_ratio']:>10.2f}"
                          f"{a['lag_ms']:>8.0f}")
            lines.append(cells)
        lines.append("")
    lines.append(f"per-frame times over {document['repeats']} interleaved repeats; x default: median against "
                 f"{document['default_stream']}; on {document['machine']['cpu']} ({document['machine']['cores']} cores)")
    return "\n".join(lines)


def add_command(commands) -> None:
    """``kinfilter bench [RECORDING...] [--repeats N] [--json FILE] [--body ID]``."""
    from kinfilter.cli_filter import add_body_option

    command = commands.add_parser("bench", help="every stream's cost per frame, and its accuracy with a reference")
    command.add_argument("recordings", nargs="*", help="tracker recordings (default: the three KERAAL trials, kinfilter data)")
    command.add_argument("--repeats", type=int, default=REPEATS, help="interleaved passes (default: %(default)s)")
    command.add_argument("--json", help="also write the figures to this JSON file")
    add_body_option(command, "time (default: each of them)")
    command.set_defaults(run=_run)


def _run(args: argparse.Namespace) -> int:
    from kinfilter.cli_common import progress

    paths = [Path(p) for p in args.recordings] or default_recordings()
    document = bench(paths, args.repeats, progress, args.body)
    print(table(document))
    if args.json is not None:
        Path(args.json).write_text(json.dumps(document, indent=1) + "\n")
    return 0
