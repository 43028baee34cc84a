"""Latency a frame of ``kinfilter live --video`` on the test video (the photograph of
tests/python/astronaut_video.py, moved and scaled across 640 x 480 frames): MediaPipe Pose's world
landmarks (model_complexity 1, tracking from frame to frame, as ``kinfilter live`` runs it) and
the filter (``MultiFilter.update``, the live loop's call, with no depth), each timed on its own;
then the whole ``kinfilter.live.run(video=...)``, whose read and output stages it prints too.
Wall time, median over the frames after the first (the first one detects, later ones track).

    .venv/bin/python benchmarks/python/bench_live_video.py [--frames 150]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import kinfilter
from kinfilter import live, video_capture
from kinfilter.mediapipe_source import PROFILE_NAME, MediaPipeSkeletonSource

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "python"))
import astronaut_video  # noqa: E402  (the test video)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=150)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        video = astronaut_video.write_video(Path(folder) / "astronaut.avi", args.frames)
        mediapipe_s, filter_s = [], []
        multi = kinfilter.MultiFilter(PROFILE_NAME)
        with video_capture.open_video(video) as session, MediaPipeSkeletonSource(depth_to_world=None) as source:
            session.start()
            while (frame := session.read(5.0)) is not None:
                t0 = time.perf_counter()
                skeletons = source.skeletons_for(frame, 5.0)
                t1 = time.perf_counter()
                multi.update([(s.user_id, s.positions_m, s.confidence) for s in skeletons], frame.t_s)
                t2 = time.perf_counter()
                mediapipe_s.append(t1 - t0)
                filter_s.append(t2 - t1)
        multi.flush()
        started = time.perf_counter()
        result = live.run(video=video, status_period_s=float("inf"))  # one period: the whole video
        whole_s = time.perf_counter() - started
    ms = ", ".join(f"{stage} {value:.2f}" for stage, value in result.status.stage_ms.items())
    print(f"{len(mediapipe_s)} frames of {astronaut_video.WIDTH_PX} x {astronaut_video.HEIGHT_PX}: "
          f"MediaPipe Pose (world landmarks) median {1e3 * np.median(mediapipe_s[1:]):.1f} ms a frame "
          f"(first, detecting: {1e3 * mediapipe_s[0]:.0f} ms); the filter median {1e3 * np.median(filter_s[1:]):.2f} ms")
    print(f"kinfilter.live.run(video=...): {result.status.frames} frames in {whole_s:.1f} s "
          f"({result.status.frames / whole_s:.1f} fps, MediaPipe's set-up included); mean ms a frame: {ms}")


if __name__ == "__main__":
    main()
