"""``kinfilter live`` through the real OpenNI2 and the real MediaPipe on the test driver's
photograph (astronaut_scene), with the network blocked for the process (a socket guard)."""

import os
import queue
import re
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest

import kinfilter

from conftest import REPO
from test_mediapipe_source import NO_NETWORK, offline, scene_uri

SUMMARY = re.compile(r"live: (?P<how>.+) after [\d.]+ s: (?P<frames>\d+) frames read, (?P<person>\d+) with a person, "
                     r"(?P<poses>\d+) filtered poses; captured (?P<captured>\d+), dropped (?P<dropped>\d+) \(full queue\), "
                     r"skipped (?P<skipped>\d+) \(device\)")
RECORDED_FRAMES = 20
PERIOD_S = 33333e-6
WAIT_S = 120.0


def summary(stdout: str) -> dict:
    found = SUMMARY.search(stdout)
    assert found, stdout
    return {k: (v if k == "how" else int(v)) for k, v in found.groupdict().items()}


def test_live_on_a_recording_writes_one_filtered_pose_per_frame_with_a_person(run_capture, tmp_path):
    r = run_capture(offline("""
        import contextlib, io
        from kinfilter.cli import main
        path = TMP + "/take.oni"
        result["recorded"] = capture.record(URI, path, FRAMES)
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            result["status"] = main(["live", path, "--out", TMP + "/poses.csv", "--queue", "2",
                                     "--save", TMP + "/live.rrd"])
        result["stdout"] = out.getvalue()
    """), URI=scene_uri(tmp_path), FRAMES=RECORDED_FRAMES)
    # Under load the recorder may take a frame or more past the limit (capture.record's own
    # caveat); the file's count is what the live run must account for.
    held = r["recorded"]
    assert held >= RECORDED_FRAMES
    assert r["status"] == 0, r["stdout"]
    s = summary(r["stdout"])
    assert s["how"] == "the recording ended"
    # Every frame the capture thread queued was read or dropped by the full queue; of the file's
    # frames, the player may lose one before its first was read (counted nowhere).
    assert s["frames"] + s["dropped"] == s["captured"]
    assert held - 1 <= s["captured"] + s["skipped"] <= held
    # The first depth frame may come before the first colour frame; every other has her.
    assert s["person"] >= s["frames"] - 1 >= 1
    assert s["poses"] == s["person"]
    poses = kinfilter.read(tmp_path / "poses.csv")
    assert poses.profile == "blazepose"
    assert len(poses.timestamps_s) == s["poses"]
    assert np.isfinite(poses.positions_m).all()
    # Each pose at the time of a recorded frame, in order (the file player counts from its
    # first frame: frame n at n - 1 periods).
    n = poses.timestamps_s / PERIOD_S
    np.testing.assert_allclose(n, np.round(n), atol=1e-3)
    assert np.all(np.diff(poses.timestamps_s) > 0) and 0 <= n.min() and n.max() < held
    assert f"saved {tmp_path / 'live.rrd'}" in r["stdout"] and (tmp_path / "live.rrd").stat().st_size > 0


def test_sigint_stops_live_and_leaves_a_complete_file(openni2_sandbox, tmp_path):
    out = tmp_path / "poses.npz"
    script = NO_NETWORK + (
        "import sys\n"
        "from kinfilter import capture\n"
        "from kinfilter.cli import main\n"
        f"sys.exit(main(['live', {scene_uri(tmp_path)!r}, '--out', {str(out)!r}, "
        f"'--openni2', {str(openni2_sandbox.library)!r}]))\n")
    process = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, cwd=tmp_path)
    lines: "queue.Queue[str]" = queue.Queue()
    reader = threading.Thread(target=lambda: [lines.put(line) for line in process.stderr], daemon=True)
    reader.start()
    try:
        # A status line comes about every second; once one shows filtered poses, interrupt.
        while True:
            line = lines.get(timeout=WAIT_S)
            found = re.search(r"live: (\d+) frames \((\d+) with a person\)", line)
            if found and int(found.group(2)) >= 3:
                break
        process.send_signal(signal.SIGINT)
        stdout, _ = process.communicate(timeout=WAIT_S)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=WAIT_S)
    reader.join(timeout=WAIT_S)
    assert process.returncode == 0, stdout
    s = summary(stdout)
    assert s["how"] == "stopped by Ctrl-C"
    assert s["frames"] + s["dropped"] <= s["captured"]  # the rest were still queued
    poses = kinfilter.read(out)
    assert len(poses.timestamps_s) == s["poses"] == s["person"] >= 3
    assert np.isfinite(poses.positions_m).all()
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith("poses")) == ["poses.npz"]


@pytest.mark.parametrize("args, message", [
    (["live", "x.oni", "--out", "poses.xlsx"], r"format: expected one of \['csv'"),
    (["live", "x.oni", "--out", "poses.bvh"], r"out: a live stream drops frames and has no constant rate, "
                                              r"which bvh files store; expected .csv, .npz or .json"),
    (["live", "x.oni", "--queue", "0"], r"--queue: expected at least 1 frame, got 0"),
])
def test_live_argument_errors_are_one_line_naming_them(tmp_path, args, message):
    done = subprocess.run([sys.executable, "-m", "kinfilter", *args], capture_output=True, text=True,
                          cwd=tmp_path, timeout=WAIT_S)
    assert done.returncode == 2
    assert re.search(message, done.stderr), done.stderr
    assert len(done.stderr.strip().splitlines()) <= 2  # argparse's usage line, then the error


def test_live_refuses_a_device_whose_depth_is_not_registered_to_its_colour(run_capture, tmp_path):
    r = run_capture(offline("""
        import contextlib, io
        from kinfilter.cli import main
        with capture.open(URI, start=False) as s:
            result["registered"] = s.depth_registered_to_color
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            result["status"] = main(["live", URI + "&registration=0", "--out", TMP + "/poses.csv"])
        result["stderr"] = err.getvalue()
    """), URI=scene_uri(tmp_path))
    assert r["registered"] is True  # the session switched the device's registration on
    assert r["status"] == 2
    assert "its depth cannot be registered to its colour image" in r["stderr"], r["stderr"]
    assert not (tmp_path / "poses.csv").exists()


def test_the_readmes_steps_for_live_without_a_camera_run_and_mediapipe_keeps_quiet(tmp_path):
    """examples/live/without_a_camera.sh as a user runs it: the test driver built, the photograph's
    scene written, a take recorded from the driver and filtered live into poses; MediaPipe's
    set-up lines (TFLite's INFO, absl's W) are not on stderr."""
    env = dict(os.environ, PATH=f"{os.path.dirname(sys.executable)}{os.pathsep}{os.environ['PATH']}")
    script = REPO / "examples" / "live" / "without_a_camera.sh"
    done = subprocess.run(["bash", str(script), str(tmp_path), "60"], capture_output=True, text=True, timeout=600,
                          env=env)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    rows = (tmp_path / "poses.csv").read_text().splitlines()
    assert len(rows) > 50, len(rows)  # a header, and a pose for (nearly) every frame of the take
    assert "the recording ended" in done.stdout + done.stderr
    for noise in ("INFO: Created TensorFlow Lite", "W0000", "absl::InitializeLog"):
        assert noise not in done.stderr, noise
    readme = (REPO / "README.md").read_text()
    assert "examples/live/without_a_camera.sh" in readme
