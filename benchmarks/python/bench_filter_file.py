"""Read, filter and write a one-hour Kinect v2 recording (108,000 frames at 30 Hz), as
``kinfilter filter`` does: wall time of each stage, best of a few repeats, on one core.

The recording is the KERAAL CTK Kinect v2 trial (kinfilter.datasets) cycled to an hour and saved in
its own text format; the target is at most 10 s in all.

    .venv/bin/python benchmarks/python/bench_filter_file.py [--format csv] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

import kinfilter
from kinfilter import datasets

TRIAL = datasets.keraal("Kinect", "CTK")
FRAMES = 108_000  # one hour at the Kinect's 30 Hz
TARGET_S = 10.0


def one_hour_file(folder: Path) -> Path:
    """The trial's rows repeated up to ``FRAMES`` rows, as the KERAAL files store them."""
    rows = TRIAL.read_text().splitlines()
    path = folder / "one_hour_kinect_v2.txt"
    path.write_text("\n".join(rows[i % len(rows)] for i in range(FRAMES)) + "\n")
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--format", choices=kinfilter.OUTPUT_FORMATS, default="csv")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core, numpy's threads included
    with tempfile.TemporaryDirectory() as folder:
        source = one_hour_file(Path(folder))
        target = Path(folder) / f"filtered.{args.format}"
        best = {"read": np.inf, "filter": np.inf, "write": np.inf, "total": np.inf}
        for _ in range(args.repeats):
            start = time.perf_counter()
            recording = kinfilter.read(source)
            read_done = time.perf_counter()
            trajectory = kinfilter.Filter(recording.profile).filter_sequence(
                recording.positions_m, recording.confidence, recording.timestamps_s)
            filter_done = time.perf_counter()
            kinfilter.write(target, trajectory, recording.profile)
            write_done = time.perf_counter()
            for stage, seconds in (("read", read_done - start), ("filter", filter_done - read_done),
                                   ("write", write_done - filter_done), ("total", write_done - start)):
                best[stage] = min(best[stage], seconds)
        frames = len(recording.timestamps_s)
        size_mb = target.stat().st_size / 1e6
    print(f"{frames} Kinect v2 frames ({frames / 30 / 3600:.2f} h at 30 Hz), {args.format} output of "
          f"{size_mb:.0f} MB, one core, best of {args.repeats}:")
    for stage in ("read", "filter", "write"):
        print(f"  {stage:6s} {best[stage]:6.2f} s")
    verdict = "met" if best["total"] <= TARGET_S else "missed"
    print(f"  total  {best['total']:6.2f} s  ({frames / best['total']:,.0f} frames/s; target {TARGET_S:.0f} s: {verdict})")


if __name__ == "__main__":
    main()
