"""A soak run: 10^6 frames of the KERAAL Kinect v2 recording, looped with a steady clock, through
one streaming ``Filter.update`` (the learner on), with a NaN joint now and then; the resident
memory (RSS) before, after the first 10^5 frames and at the end. Memory that keeps growing after
the first frames is a leak.

Not for CI (a few minutes): ``.venv/bin/python benchmarks/python/soak.py [--frames 1000000]``
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import kinfilter
from kinfilter import datasets



def rss_mib() -> float:
    """The process's resident memory now (not its peak), from /proc."""
    with open("/proc/self/statm", encoding="ascii") as statm:
        pages = int(statm.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=1_000_000)
    args = parser.parse_args()
    positions = kinfilter.read(datasets.keraal("Kinect", "CTK")).positions_m
    # A joint the tracker lost: every 97th frame has a NaN hand.
    spoiled = positions.copy()
    spoiled[::97, 7, 1] = np.nan
    f = kinfilter.Filter("kinect_v2")
    before = rss_mib()
    print(f"RSS before: {before:.1f} MiB")
    start = time.perf_counter()
    non_finite = 0
    for k in range(args.frames):
        pose = f.update(spoiled[k % len(spoiled)], t_s=k / 30.0)
        if pose is not None and not np.isfinite(pose.positions_m).all():
            non_finite += 1
        if k + 1 == min(100_000, args.frames):
            print(f"RSS after {k + 1} frames: {rss_mib():.1f} MiB")
    f.flush()
    seconds = time.perf_counter() - start
    print(f"RSS after {args.frames} frames: {rss_mib():.1f} MiB "
          f"({seconds:.0f} s, {seconds / args.frames * 1e6:.1f} us per frame, {non_finite} non-finite poses)")


if __name__ == "__main__":
    main()
