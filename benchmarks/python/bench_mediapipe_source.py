"""The MediaPipe skeleton source's cost a frame on the test photograph (scikit-image's astronaut,
512 x 512): MediaPipe Pose (model_complexity 1, tracking from frame to frame, as ``kinfilter
live`` runs it) and the lifting of its 33 landmarks with the test scene's depth map. Wall time,
median over the frames after the first (the first one detects, later ones track).

    .venv/bin/python benchmarks/python/bench_mediapipe_source.py [--frames 60]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from kinfilter.mediapipe_source import MediaPipeSkeletonSource, lift_landmarks

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "python"))
import astronaut_scene  # noqa: E402  (the test scene: the photograph and its depth map)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60)
    args = parser.parse_args()
    from PIL import Image

    color = np.asarray(Image.open(astronaut_scene.IMAGE).convert("RGB"))
    depth = astronaut_scene.depth_map_mm()

    def pinhole(x_px, y_px, depth_m):  # the driver's 1 rad field of view across the image
        return np.array([(x_px / depth.shape[1] - 0.5) * depth_m * 2 * np.tan(0.5),
                         (0.5 - y_px / depth.shape[0]) * depth_m * 2 * np.tan(0.375), depth_m])

    pose_s, lift_s = [], []
    with MediaPipeSkeletonSource(pinhole) as source:
        for _ in range(args.frames):
            t0 = time.perf_counter()
            pixels, visibility = source.landmarks(color)
            t1 = time.perf_counter()
            lift_landmarks(pixels, visibility, depth, 0.001, pinhole)
            t2 = time.perf_counter()
            pose_s.append(t1 - t0)
            lift_s.append(t2 - t1)
    print(f"MediaPipe Pose: median {1e3 * np.median(pose_s[1:]):.1f} ms a frame (first, detecting: "
          f"{1e3 * pose_s[0]:.0f} ms); lifting 33 landmarks: median {1e3 * np.median(lift_s[1:]):.2f} ms "
          f"({args.frames} frames)")


if __name__ == "__main__":
    main()
