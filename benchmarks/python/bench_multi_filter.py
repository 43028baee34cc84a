"""Six people at 30 Hz through ``kinfilter.MultiFilter.update`` (one Filter with its limb
learner per body): the three KERAAL Kinect v2 recordings, each twice, 1 m apart, as one
tracker's frames. Prints the CPU time of a frame, of a person in it, and the share of one core
the stream takes at 30 Hz, as the median over several fresh streams (and their range: the
machine is shared, and a busy moment shows in the spread), against the issue's budget of 1 %;
and the same stream through six Filters of their own, so that what MultiFilter's bookkeeping
adds is the difference.

    .venv/bin/python benchmarks/python/bench_multi_filter.py [--repeats 9] [--passes 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import kinfilter
from kinfilter import datasets

PEOPLE = 6
RATE_HZ = 30.0
# The budget: six people at 30 Hz in at most 1 % of one core.
BUDGET_PERCENT = 1.0


def six_people() -> np.ndarray:
    """(T, 6, 25, 3): person p is KERAAL CTK, ELK or RTK (p mod 3), p metres to the side."""
    trials = [kinfilter.read(datasets.keraal("Kinect", t)).positions_m for t in ("CTK", "ELK", "RTK")]
    frames = min(len(t) for t in trials)
    return np.stack([trials[p % 3][:frames] + np.array([1.0 * p, 0.0, 0.0]) for p in range(PEOPLE)], axis=1)


def stream_cpu_seconds(people: np.ndarray, passes: int) -> float:
    """CPU seconds of one stream: the recording ``passes`` times over, from a fresh MultiFilter
    (the learners' first learn_frames frames included)."""
    multi = kinfilter.MultiFilter("kinect_v2")
    frames = len(people)
    start = time.process_time()
    for k in range(frames * passes):
        multi.update([(p + 1, people[k % frames, p], None) for p in range(PEOPLE)], k / RATE_HZ)
    return time.process_time() - start


def separate_cpu_seconds(people: np.ndarray, passes: int) -> float:
    """The same stream through six Filters of their own: what MultiFilter's bookkeeping adds is
    the difference."""
    filters = [kinfilter.Filter("kinect_v2") for _ in range(PEOPLE)]
    frames = len(people)
    start = time.process_time()
    for k in range(frames * passes):
        for p, f in enumerate(filters):
            f.update(people[k % frames, p], None, k / RATE_HZ)
    return time.process_time() - start


def percent_of_core(seconds_a_frame: float) -> float:
    return 100.0 * seconds_a_frame * RATE_HZ


def report(name: str, seconds_a_frame: list) -> str:
    """One line: the median CPU time of a frame and of a person, its share of one core at 30 Hz,
    and the range of that share over the streams."""
    median = statistics.median(seconds_a_frame)
    low, high = percent_of_core(min(seconds_a_frame)), percent_of_core(max(seconds_a_frame))
    return (f"{name:22s} {median * 1e6:6.0f} µs a frame, {median * 1e6 / PEOPLE:4.0f} µs a person: "
            f"{percent_of_core(median):.2f} % of one core (streams {low:.2f} to {high:.2f} %)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9, help="fresh streams timed; the median counts")
    parser.add_argument("--passes", type=int, default=3, help="times each stream plays the recordings")
    args = parser.parse_args()
    people = six_people()
    frames = len(people) * args.passes
    multi = [stream_cpu_seconds(people, args.passes) / frames for _ in range(args.repeats)]
    alone = [separate_cpu_seconds(people, args.passes) / frames for _ in range(args.repeats)]
    print(f"{PEOPLE} people at {RATE_HZ:g} Hz, {frames} frames a stream, CPU time, median of {args.repeats} streams:")
    print(report("MultiFilter.update", multi))
    print(report("six Filter.update", alone))
    verdict = "within" if percent_of_core(statistics.median(multi)) <= BUDGET_PERCENT else "over"
    print(f"MultiFilter: {verdict} the budget of {BUDGET_PERCENT:g} % of one core")


if __name__ == "__main__":
    main()
