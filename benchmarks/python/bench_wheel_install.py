"""The wheel's size and the time from nothing to the first filtered pose: a fresh venv,
``pip install`` of the wheel (its dependencies from pip's cache, which a first untimed install
warms), then a new interpreter that imports kinfilter, reads the CMU BVH walk and streams its
frames into a Filter until the first pose comes out. Median of a few repeats.

    make wheel
    .venv/bin/python benchmarks/python/bench_wheel_install.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

from kinfilter import datasets

DIST = Path(__file__).resolve().parents[2] / "dist"
FIRST_POSE = """
import sys, kinfilter
recording = kinfilter.read(sys.argv[1])
f = kinfilter.Filter(recording.profile)
for i, t_s in enumerate(recording.timestamps_s):
    confidence = None if recording.confidence is None else recording.confidence[i]
    pose = f.update(recording.positions_m[i], confidence, t_s=float(t_s))
    if pose is not None:
        print(i + 1)
        break
"""


def the_wheel() -> Path:
    wheels = sorted(DIST.glob("kinfilter-*.whl"))
    if len(wheels) != 1:
        sys.exit(f"expected one wheel in {DIST}, found {[w.name for w in wheels]}: run make wheel")
    return wheels[0]


def step(command, env) -> tuple:
    """(seconds, stdout) of a command that must succeed."""
    start = time.perf_counter()
    done = subprocess.run([str(c) for c in command], capture_output=True, text=True, env=env)
    if done.returncode:
        sys.exit(f"{' '.join(map(str, command))}: exit status {done.returncode}\n{done.stdout}\n{done.stderr}")
    return time.perf_counter() - start, done.stdout


def install_to_first_pose(wheel: Path, bvh: Path, folder: Path) -> dict:
    """Seconds of each stage in ``folder``; the venv's bin is the whole PATH (no compiler)."""
    venv = folder / "venv"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env.update(PATH=str(venv / "bin"), PYTHONNOUSERSITE="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    seconds = {"venv": step([sys.executable, "-m", "venv", venv], env)[0]}
    seconds["pip install"] = step([venv / "bin" / "python", "-m", "pip", "install", "-q", "--only-binary", ":all:",
                                   wheel], env)[0]
    seconds["first pose"], frames = step([venv / "bin" / "python", "-c", FIRST_POSE, bvh], env)
    seconds["frames fed"] = int(frames)
    seconds["total"] = seconds["venv"] + seconds["pip install"] + seconds["first pose"]
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    wheel, bvh = the_wheel(), datasets.path("cmu_mocap/scaled_131_01.bvh")
    with zipfile.ZipFile(wheel) as archive:
        unpacked = sum(i.file_size for i in archive.infolist())
    runs = []
    for repeat in range(args.repeats + 1):  # the first warms pip's cache and is not counted
        with tempfile.TemporaryDirectory() as folder:
            seconds = install_to_first_pose(wheel, bvh, Path(folder))
        if repeat:
            runs.append(seconds)
    print(f"{wheel.name}: {wheel.stat().st_size / 1e6:.1f} MB ({unpacked / 1e6:.1f} MB installed)")
    print(f"install to first pose, warm pip cache, median of {args.repeats}:")
    for stage in ("venv", "pip install", "first pose", "total"):
        print(f"  {stage:11s} {statistics.median(r[stage] for r in runs):5.1f} s")
    print(f"  (the first pose after {runs[0]['frames fed']} frames of {bvh.name}: the interpolation's delay)")


if __name__ == "__main__":
    main()
