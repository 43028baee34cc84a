"""``kinfilter live --video`` and ``--camera``: an ordinary video through OpenCV and the real
MediaPipe's world landmarks, with the network blocked for the process. The video is made here
from the live tests' photograph, moved and scaled across its frames (astronaut_video). No camera
is attached to this machine: ``--camera`` is tested on its error path, and the camera's
drop-oldest queue on a stand-in for OpenCV's capture."""

import json
import re
import subprocess
import sys

import numpy as np
import pytest

import kinfilter
from kinfilter import _core, live, video_capture
from kinfilter.mediapipe_source import world_skeleton

import astronaut_video
from conftest import REPO
from test_live import WAIT_S, summary
from test_mediapipe_source import NO_NETWORK

FRAMES = 24
PROFILE = _core.profile("blazepose")


def joint(name: str) -> int:
    return PROFILE.joint_index(name)


@pytest.fixture(scope="module")
def video(tmp_path_factory):
    return astronaut_video.write_video(tmp_path_factory.mktemp("video") / "astronaut.avi", FRAMES)


def run_offline(script: str, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", NO_NETWORK + script], capture_output=True, text=True, cwd=cwd,
                          timeout=WAIT_S * 2)


def check_metres_and_hip_centred(positions: np.ndarray) -> None:
    """(T, 35, 3) poses of the photograph's person: MediaPipe's world landmarks in Kinect v2's
    camera space (x to the camera's left, y up, z away)."""
    assert np.isfinite(positions).all()
    # The origin is between her hips in every frame, however the photograph moved and was scaled.
    assert np.abs(positions[:, joint("pelvis")]).max() < 0.05
    # Metres: an adult's shoulders are some 0.3-0.45 m apart and her neck half a metre above
    # the hips (pixels or centimetres would be hundreds); the neck is above: y is up.
    shoulders_m = np.linalg.norm(positions[:, joint("left_shoulder")] - positions[:, joint("right_shoulder")], axis=1)
    assert (0.25 < shoulders_m).all() and (shoulders_m < 0.5).all(), shoulders_m
    neck_up_m = positions[:, joint("neck"), 1] - positions[:, joint("pelvis"), 1]
    assert (0.2 < neck_up_m).all() and (neck_up_m < 0.8).all(), neck_up_m
    # Her right side is the image's left, where x points.
    assert (positions[:, joint("right_shoulder"), 0] > positions[:, joint("left_shoulder"), 0]).all()


def test_live_video_through_the_cli_filters_her_in_every_frame(video, tmp_path):
    done = run_offline(
        "import sys\n"
        "from kinfilter.cli import main\n"
        f"sys.exit(main(['live', '--video', {str(video)!r}, '--out', 'poses.csv', '--save', 'live.rrd']))\n",
        tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    s = summary(done.stdout)
    assert s["how"] == "the video ended"
    # A file waits for the loop: every frame read, none dropped.
    assert s["frames"] == s["captured"] == FRAMES and s["dropped"] == s["skipped"] == 0
    assert s["person"] == s["poses"] == FRAMES
    poses = kinfilter.read(tmp_path / "poses.csv")
    assert poses.profile == "blazepose"
    # At the video's own frame times, not the loop's.
    np.testing.assert_allclose(poses.timestamps_s, np.arange(FRAMES) / astronaut_video.FPS, atol=1e-6)
    check_metres_and_hip_centred(poses.positions_m)
    assert "wrote poses.csv" in done.stdout and "saved live.rrd" in done.stdout
    assert (tmp_path / "live.rrd").stat().st_size > 0
    for noise in ("INFO: Created TensorFlow Lite", "W0000", "absl::InitializeLog"):
        assert noise not in done.stderr, noise


def test_live_video_through_the_python_api_gives_the_filtered_world_landmarks(video, tmp_path):
    done = run_offline(f"""
import json
import numpy as np
from pathlib import Path
from kinfilter import live, video_capture
from kinfilter.mediapipe_source import MediaPipeSkeletonSource
result = live.run(video=Path({str(video)!r}), out=Path("poses.npz"))
raw = []
with video_capture.open_video({str(video)!r}) as session, MediaPipeSkeletonSource(depth_to_world=None) as source:
    session.start()
    while (frame := session.read(5.0)) is not None:
        raw.append([s.positions_m.tolist() for s in source.skeletons_for(frame, 5.0)])
print(json.dumps({{"frames": result.status.frames, "poses": result.status.poses, "dropped": result.status.dropped,
                  "written": [str(p) for p in result.written], "raw": raw}}))
""", tmp_path)
    assert done.returncode == 0, done.stderr
    r = json.loads(done.stdout.splitlines()[-1])
    assert r["frames"] == r["poses"] == FRAMES and r["dropped"] == 0
    assert r["written"] == ["poses.npz"]
    assert [len(found) for found in r["raw"]] == [1] * FRAMES  # MediaPipe finds her in every frame
    raw = np.array([found[0] for found in r["raw"]])
    np.testing.assert_allclose(raw[:, joint("pelvis")], 0.0, atol=0.01)  # MediaPipe's origin
    check_metres_and_hip_centred(raw)
    poses = kinfilter.read(tmp_path / "poses.npz")
    check_metres_and_hip_centred(poses.positions_m)
    # Filtered: every pose went through the model. Her shoulders, which MediaPipe sees clearly
    # (observed), stay near where it put them, with its estimate's jumps from frame to frame
    # (its depth moves by up to some 20 cm as the photograph is scaled) smoothed.
    flags = np.load(tmp_path / "poses.npz")["flags"]
    for name in ("left_shoulder", "right_shoulder"):
        assert (flags[:, joint(name)] & int(_core.JointFlag.observed)).all(), name
        assert np.linalg.norm(poses.positions_m[:, joint(name)] - raw[:, joint(name)], axis=1).mean() < 0.04, name
        path_m = [np.linalg.norm(np.diff(p[:, joint(name)], axis=0), axis=1).sum() for p in (raw, poses.positions_m)]
        assert path_m[1] < path_m[0], (name, path_m)


@pytest.mark.parametrize("args, message", [
    (["--video", "missing.avi"], r"^kinfilter: --video missing.avi: no such file$"),
    (["--video", "not_a_video.avi"], r"^kinfilter: --video not_a_video.avi: OpenCV cannot read it as a video"),
    # No camera on this machine (and none at index 99 on any): the index does not open.
    (["--camera", "99"], r"^kinfilter: --camera 99: no camera opens at this index$"),
    (["--camera", "-1"], r"argument --camera: expected a camera index of 0 or more, got '-1'$"),
    (["x.oni", "--video", "v.avi"], r"argument --video: not allowed with argument uri$"),
    (["--video", "v.avi", "--camera", "0"], r"argument --camera: not allowed with argument --video$"),
])
def test_bad_video_and_camera_arguments_are_one_line_naming_them(tmp_path, args, message):
    (tmp_path / "not_a_video.avi").write_text("these are not the frames of a video\n")
    done = subprocess.run([sys.executable, "-m", "kinfilter", "live", *args], capture_output=True, text=True,
                          cwd=tmp_path, timeout=WAIT_S)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert re.search(message, lines[-1]), done.stderr
    assert len(lines) <= 2, done.stderr  # argparse's usage line, then the error; OpenCV's own lines held back


def test_the_api_takes_one_source_and_names_what_does_not_open(tmp_path):
    with pytest.raises(ValueError, match=r"video, camera: expected one source, got 2"):
        live.run(video=tmp_path / "v.avi", camera=0)
    with pytest.raises(ValueError, match=r"uri, video: expected one source, got 2"):
        live.run("take.oni", video=tmp_path / "v.avi")
    with pytest.raises(kinfilter.CaptureError, match=r"^video= .*missing.avi: no such file$"):
        video_capture.open_video(tmp_path / "missing.avi")
    with pytest.raises(ValueError, match=r"camera= True: expected a camera index of 0 or more"):
        video_capture.open_camera(True)


class _StandInCamera:
    """What VideoSession reads of OpenCV's capture: ``count`` frames, then a failed read (a camera
    unplugged)."""

    def __init__(self, count: int) -> None:
        self.left = count

    def read(self):
        if self.left == 0:
            return False, None
        self.left -= 1
        return True, np.full((4, 6, 3), self.left, np.uint8)

    def release(self) -> None:
        pass


def test_a_camera_that_the_loop_does_not_keep_up_with_drops_its_oldest_frames_counted():
    session = video_capture.VideoSession(_StandInCamera(10), "camera stand-in", False, 3)
    session.start()
    session._thread.join(WAIT_S)  # the reader ran to the camera's failure with nobody reading
    assert (session.stats.captured, session.stats.dropped) == (10, 7)
    # The newest three are kept, in order, timed by the clock from 0 at the first frame.
    frames = [session.read(1.0) for _ in range(3)]
    assert [int(f.color[0, 0, 0]) for f in frames] == [2, 1, 0]
    assert all(0.0 < a.t_s < b.t_s for a, b in zip(frames, frames[1:]))
    with pytest.raises(kinfilter.CaptureError, match=r"camera stand-in: the camera stopped delivering frames"):
        session.read(1.0)
    session.close()


def test_world_landmarks_make_a_blazepose_skeleton_turned_about_z():
    world_m = np.column_stack([np.linspace(-0.3, 0.3, 33), np.linspace(-0.8, 0.8, 33), np.linspace(0.0, 0.1, 33)])
    visibility = np.linspace(0.0, 1.0, 33)
    skeleton = world_skeleton(world_m, visibility)
    # 180 degrees about z: x to the camera's left and y up, z still away from the camera.
    np.testing.assert_allclose(skeleton.positions_m[:33], world_m * [-1, -1, 1])
    np.testing.assert_allclose(skeleton.confidence[:33], visibility)
    left, right = joint("left_hip"), joint("right_hip")
    np.testing.assert_allclose(skeleton.positions_m[joint("pelvis")], (skeleton.positions_m[left] + skeleton.positions_m[right]) / 2)
    assert skeleton.confidence[joint("pelvis")] == min(visibility[left], visibility[right])
    with pytest.raises(ValueError, match=r"world_m: expected shape \(33, 3\), got \(33, 2\)"):
        world_skeleton(np.zeros((33, 2)), visibility)


def test_opencv_comes_with_the_mediapipe_extra():
    pyproject = (REPO / "pyproject.toml").read_text()
    extra = re.search(r"^mediapipe = \[(.*)\]$", pyproject, re.M).group(1)
    assert "opencv-contrib-python" in extra  # the cv2 MediaPipe itself depends on, declared as ours
