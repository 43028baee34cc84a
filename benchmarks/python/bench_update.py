"""Microseconds per streaming ``Filter.update`` call on the KERAAL Kinect v2 recordings, with the
limb learner on (the default) and off, each frame with its confidence and timestamp as a live
tracker gives them. Wall time per frame over a whole recording, best of several streams (the
machine is shared: the best run is the one least disturbed).

    .venv/bin/python benchmarks/python/bench_update.py [--streams 30]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import kinfilter
from kinfilter import datasets

TRIALS = ("CTK", "ELK", "RTK")
# The budget for a streaming update with learning on CTK, the recording the issue measured (ELK's
# core alone takes longer: its arms lie along the trunk, see benchmarks/README.md).
TARGET_US = 25.0


def best_update_us(learn: bool, positions: np.ndarray, confidence: np.ndarray, streams: int) -> float:
    """Microseconds per ``update`` over the whole recording, best of ``streams`` fresh filters."""
    best = float("inf")
    for _ in range(streams):
        f = kinfilter.Filter("kinect_v2", learn=learn)
        start = time.perf_counter()
        for k in range(len(positions)):
            f.update(positions[k], confidence[k], k / 30.0)
        f.flush()
        best = min(best, (time.perf_counter() - start) / len(positions))
    return best * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--streams", type=int, default=30, help="timed streams per case; the best counts")
    args = parser.parse_args()
    print(f"{'trial':6s} {'frames':>6s} {'learn on (us)':>14s} {'learn off (us)':>15s} {'learner (us)':>13s}")
    learn_on = {}
    for trial in TRIALS:
        recording = kinfilter.read(datasets.keraal("Kinect", trial))
        positions, confidence = recording.positions_m, recording.confidence
        on = best_update_us(True, positions, confidence, args.streams)
        off = best_update_us(False, positions, confidence, args.streams)
        print(f"{trial:6s} {len(positions):6d} {on:14.1f} {off:15.1f} {on - off:13.1f}")
        learn_on[trial] = on
    verdict = "within" if learn_on["CTK"] <= TARGET_US else "over"
    print(f"learn on, CTK: {learn_on['CTK']:.1f} us a frame, {verdict} the target of {TARGET_US:.0f} us")


if __name__ == "__main__":
    main()
