"""Writes benchmarks/README.md from the JSON of ``kinfilter bench`` and of the C++ Google
Benchmark, so that every figure in it comes from a run (the commands are in the README).

    .venv/bin/python benchmarks/render_readme.py benchmarks/bench.json benchmarks/bench_filter.json \\
        > benchmarks/README.md
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from kinfilter import bench
from kinfilter.formats import body_label

HARNESS_COMMAND = ".venv/bin/kinfilter bench --json benchmarks/bench.json"
CPP_COMMAND = ("build/cpp/benchmarks/cpp/bench_filter --benchmark_min_time=0.5 --benchmark_repetitions=5 \\\n"
               "  --benchmark_report_aggregates_only=true --benchmark_out=benchmarks/bench_filter.json "
               "--benchmark_out_format=json")
RENDER_COMMAND = (".venv/bin/python benchmarks/render_readme.py benchmarks/bench.json benchmarks/bench_filter.json "
                  "> benchmarks/README.md")
# The harness's goal: kinfilter's full body against OpenSim's one arm, per frame.
OPENSIM_GOAL = 100.0
PEERS = ("one_euro_mediapipe", "one_euro_default", "holt_kinect_sdk")


def _number(value: float, digits: int = 2) -> str:
    return f"{value:,.{digits}f}"


def harness(document: dict) -> list:
    m = document["machine"]
    lines = ["## `kinfilter bench`: every stream, in one process and one run", "",
             f"Machine: {m['cpu']}, {m['cores']} cores, {m['system']}, Python {m['python']}, kinfilter {m['kinfilter']}; "
             "other jobs shared it while it ran.", "",
             "```sh", "make test   # builds and installs everything", HARNESS_COMMAND, "```", "",
             f"Per-frame wall time of each stream, timed inside the C++ core (OpenSim around each solver call), "
             f"over {document['repeats']} repeats taken in turn across the streams; `learn` is the learner's one "
             "NumPy pass over the recording, per frame, counted in the frames a second. x default: the median "
             f"against `{document['default_stream']}`. Accuracy (with the KERAAL reference): mean position error "
             "of the arm joints and of the right arm (the one OpenSim models), the mean arm-joint error and the "
             "jitter (acceleration error) as ratios to the raw tracker's, and the lag added to raw.", ""]
    for entry in document["recordings"]:
        lines += [f"### {body_label(entry['recording'], entry['body_id'])} ({entry['frames']} frames, against {entry['reference'] or 'no reference'})",
                  "", "| stream | median us | p90 us | p99 us | learn us | frames/s | x default | arm cm | right arm cm "
                  "| error x raw | jitter x raw | lag ms |", "|---|" + "---:|" * 11]
        for name, s in entry["streams"].items():
            f, a = s["frame_us"], s["accuracy"]
            cells = [name, _number(f["median"]), _number(f["p90"]), _number(f["p99"]),
                     _number(s["learner_us_per_frame"]), _number(s["frames_per_s"], 0),
                     _number(s["ratio_to_default"]["median"], 3)]
            cells += (["–"] * 5 if a is None else
                      [_number(a["arm_error_cm"]), _number(a["right_arm_error_cm"]), _number(a["error_ratio"]),
                       _number(a["jitter_ratio"]), _number(a["lag_ms"], 0)])
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    lines += goals(document)
    return lines


def goals(document: dict) -> list:
    default = document["default_stream"]
    lines = ["### Against the peers", "",
             f"| recording | `{default}` median us | OpenSim one arm median us | OpenSim / kinfilter "
             f"(goal >= {OPENSIM_GOAL:.0f}) | " + " | ".join(f"{p} median us" for p in PEERS) + " | model over Holt us |",
             "|---|" + "---:|" * (4 + len(PEERS))]
    for entry in document["recordings"]:
        streams = entry["streams"]
        ours = streams[default]["frame_us"]["median"]
        opensim = streams.get(bench.OPENSIM_STREAM)
        if opensim is None:
            cells = ["not installed", "–"]
        else:
            times = opensim["frame_us"]["median"] / ours
            cells = [_number(opensim["frame_us"]["median"]),
                     f"{times:.0f}: {'met' if times >= OPENSIM_GOAL else 'missed'}"]
        peers = [_number(streams[p]["frame_us"]["median"]) for p in PEERS]
        holt = streams["holt_kinect_sdk"]["frame_us"]["median"]
        lines.append("| " + " | ".join([body_label(entry["recording"], entry["body_id"]), _number(ours), *cells, *peers, _number(ours - holt)]) + " |")
    return lines + [""]


def google_benchmark(document: dict) -> list:
    lines = ["## C++ core (Google Benchmark, `benchmarks/cpp/bench_filter.cpp`)", "",
             "```sh", "make test-cpp   # configures and builds build/cpp, benchmarks included", CPP_COMMAND, "```", "",
             "Medians of the repetitions. `full_frame/*` is one full-body Kinect v2 frame through "
             "`PoseFilter::update` (KERAAL CTK, or ELK, lying down: the slowest), cycled; `published`: Algorithm 1's "
             "stages without the observation tests and the smoother; `fit_depth`: with a 512 x 424 depth map "
             "each frame, the depth check reading every joint's patch. Its per-frame median and 90th percentile are the "
             "`frame_median_ns` and `frame_p90_ns` counters. `arm_ik` is one arm through `solve_limb`, "
             "`depth_check_pose` the depth check alone on one pose, `collision_*` the self-collision stages, `spline_sample` one cubic sample of 25 joints, "
             "`filter_sequence` the 197-frame CTK recording, `one_euro_frame` and `holt_frame` the peers on one "
             "full-body frame.", "",
             ""]
    medians = [b for b in document["benchmarks"] if b.get("aggregate_name") == "median"]
    for title, rows in (("", [b for b in medians if not b["run_name"].startswith("collision_")]),
                        ("### Collision", [b for b in medians if b["run_name"].startswith("collision_")])):
        lines += ([title, ""] if title else []) + ["| benchmark | CPU time | frame median | frame p90 |",
                                                   "|---|---:|---:|---:|"]
        for b in rows:
            cells = [f"`{b['run_name']}`", f"{b['cpu_time']:,.1f} {b['time_unit']}"]
            cells += [f"{b[c]:,.0f} ns" if c in b else "–" for c in ("frame_median_ns", "frame_p90_ns")]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    context = document["context"]
    lines += [f"Machine: {context.get('num_cpus')} CPUs at {context.get('mhz_per_cpu')} MHz, "
              f"{context.get('library_build_type')} Google Benchmark library, run {context.get('date')}.", ""]
    return lines


def render(harness_document: dict, cpp_document: dict) -> str:
    lines = ["# Benchmarks", "",
             "Written by `benchmarks/render_readme.py` from the JSON beside it (`bench.json`, `bench_filter.json`); "
             "to measure again on your machine, run the commands below, then", "", "```sh", RENDER_COMMAND, "```", ""]
    lines += harness(harness_document) + google_benchmark(cpp_document)
    lines += ["## Python scripts", "",
              "`benchmarks/python/bench_filter_sequence.py` (frames a second of `Filter.filter_sequence`, learner on "
              "and off), `bench_update.py` (the streaming `update`), `bench_filter_file.py` (a one-hour recording "
              "read, filtered and written, as `kinfilter filter` does it) and `bench_multi_filter.py` (six people "
              "at 30 Hz through `kinfilter.MultiFilter`, with `build/cpp/benchmarks/cpp/bench_multi_filter` its C++ "
              "twin) print their own figures; `outputs_identical.py OUT.npz [BEFORE.npz]` writes every stream's "
              "outputs on the KERAAL C-0 trials, the Azure recording and the CMU walk and says which differ from an "
              "earlier build's; the fault and soak runs are in `faults.md`.", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("harness", help="JSON of kinfilter bench --json")
    parser.add_argument("cpp", help="JSON of bench_filter --benchmark_out")
    args = parser.parse_args(argv)
    sys.stdout.write(render(json.loads(Path(args.harness).read_text()), json.loads(Path(args.cpp).read_text())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
