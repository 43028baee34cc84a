"""Frames per second of ``Filter.filter_sequence`` on the KERAAL Kinect v2 recordings, with the
limb learner on (the default) and off (fixed Contini lengths), and the cost of a streaming
``Filter.update`` call. One core; best of several repeats.

    .venv/bin/python benchmarks/python/bench_filter_sequence.py [--repeats 50]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import kinfilter
from kinfilter import datasets

TRIALS = ("CTK", "ELK", "RTK")


def load(trial: str) -> np.ndarray:
    return kinfilter.read(datasets.keraal("Kinect", trial)).positions_m


def best_seconds(f: kinfilter.Filter, positions: np.ndarray, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        f.filter_sequence(positions)
        best = min(best, time.perf_counter() - start)
    return best


def best_update_seconds(learn: bool, positions: np.ndarray, repeats: int) -> float:
    """Seconds per ``update`` call over the whole recording, best of ``repeats`` streams."""
    best = float("inf")
    for _ in range(repeats):
        f = kinfilter.Filter("kinect_v2", learn=learn)
        start = time.perf_counter()
        for k, frame in enumerate(positions):
            f.update(frame, t_s=k / 30.0)
        best = min(best, (time.perf_counter() - start) / len(positions))
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=50, help="timed runs per case; the best counts")
    args = parser.parse_args()
    print(f"{'trial':6s} {'frames':>6s} {'learn on (frames/s)':>20s} {'learn off (frames/s)':>21s}")
    totals = {True: [0, 0.0], False: [0, 0.0]}
    for trial in TRIALS:
        positions = load(trial)
        rates = {}
        for learn in (True, False):
            seconds = best_seconds(kinfilter.Filter("kinect_v2", learn=learn), positions, args.repeats)
            rates[learn] = len(positions) / seconds
            totals[learn][0] += len(positions)
            totals[learn][1] += seconds
        print(f"{trial:6s} {len(positions):6d} {rates[True]:20,.0f} {rates[False]:21,.0f}")
    print(f"{'all':6s} {totals[True][0]:6d} {totals[True][0] / totals[True][1]:20,.0f} "
          f"{totals[False][0] / totals[False][1]:21,.0f}")
    positions = load(TRIALS[0])
    streams = max(1, args.repeats // 10)
    for learn in (True, False):
        micros = best_update_seconds(learn, positions, streams) * 1e6
        print(f"streaming update, learn {'on' if learn else 'off'}: {micros:.1f} us a frame ({TRIALS[0]})")


if __name__ == "__main__":
    main()
