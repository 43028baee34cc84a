"""The MediaPipe skeleton source: its depth lifting on small maps, and MediaPipe Pose itself on a
real photograph served as colour by the OpenNI2 test driver (astronaut_scene), through the real
OpenNI2, with the network blocked for the process."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from kinfilter import _core
from kinfilter.camera_space import FROM_OPENNI2_WORLD
from kinfilter.mediapipe_source import LiftConfig, lift_landmarks, patch_depth

import astronaut_scene

# Installed in a capture script before MediaPipe is imported: any connection raises, so a model
# that MediaPipe would download (complexities 0 and 2) fails the test instead of being fetched.
NO_NETWORK = """
import socket
def _refuse(*args, **kwargs):
    raise OSError("network blocked in this test")
socket.socket.connect = _refuse
socket.socket.connect_ex = _refuse
socket.create_connection = _refuse
"""


def offline(body: str) -> str:
    """A capture script's body run with the network blocked."""
    return NO_NETWORK + textwrap.dedent(body)


def scene_uri(tmp_path) -> str:
    color, depth = astronaut_scene.write_scene(tmp_path)
    return f"kinfilter-test://astronaut?color_file={color}&depth_file={depth}"


def flat_converter(x_px, y_px, depth_m):
    return np.array([x_px, y_px, depth_m])


def test_a_patch_on_one_surface_gives_its_depth_and_full_validity():
    depth = np.full((20, 20), 1500, dtype=np.uint16)
    depth[8, 8] = 0  # one hole inside the patch
    depth_m, validity = patch_depth(depth, 0.001, 9.2, 9.6)
    assert depth_m == pytest.approx(1.5)
    assert validity == pytest.approx(48 / 49)


def test_holes_and_edges_are_rejected():
    holes = np.zeros((20, 20), dtype=np.uint16)
    holes[::3, ::3] = 1500  # most of every patch has no depth
    assert patch_depth(holes, 0.001, 10, 10) == (pytest.approx(np.nan, nan_ok=True), 0.0)
    edge = np.full((20, 20), 2600, dtype=np.uint16)
    edge[:, :10] = 1500  # a body's outline against the wall through the patch
    depth_m, validity = patch_depth(edge, 0.001, 10, 10)
    assert np.isnan(depth_m) and validity == 0.0
    # Beside the edge, the patch is on the body alone.
    assert patch_depth(edge, 0.001, 5, 10) == (pytest.approx(1.5), 1.0)
    assert patch_depth(edge, 0.001, -1, 10)[1] == 0.0  # off the map


def test_lifted_landmarks_make_a_blazepose_skeleton_with_midpoints():
    profile = _core.profile("blazepose")
    depth = np.full((40, 60), 2000, dtype=np.uint16)
    depth[:, 45:] = 0  # a hole
    pixels = np.column_stack([4.0 + 2 * np.arange(33), np.full(33, 10.0)])  # the last ones off the map
    visibility = np.linspace(0.0, 1.0, 33)
    skeleton = lift_landmarks(pixels, visibility, depth, 0.001, flat_converter)
    assert skeleton.positions_m.shape == (profile.joint_count, 3) == (35, 3)
    # Of a landmark's 7 x 7 patch, the columns left of the hole have depth; at least half must.
    validity = np.clip(48 - pixels[:, 0], 0, 7) / 7
    seen = validity >= 0.5
    # In Kinect v2's camera space: the converter's x negated (kinfilter.camera_space).
    np.testing.assert_allclose(skeleton.positions_m[:33][seen],
                               np.column_stack([-pixels[seen, 0], pixels[seen, 1], np.full(seen.sum(), 2.0)]))
    np.testing.assert_allclose(skeleton.confidence[:33], np.where(seen, visibility * validity, 0.0))
    assert np.isnan(skeleton.positions_m[:33][~seen]).all() and 0 < seen.sum() < 33
    for joint, (a, b) in (("pelvis", ("left_hip", "right_hip")), ("neck", ("left_shoulder", "right_shoulder"))):
        ia, ib = profile.joint_index(a), profile.joint_index(b)
        np.testing.assert_allclose(skeleton.positions_m[profile.joint_index(joint)],
                                   (skeleton.positions_m[ia] + skeleton.positions_m[ib]) / 2)
        assert skeleton.confidence[profile.joint_index(joint)] == min(skeleton.confidence[ia], skeleton.confidence[ib])


@pytest.mark.parametrize("call, message", [
    (lambda: lift_landmarks(np.zeros((32, 2)), np.zeros(33), np.zeros((4, 4)), 0.001, flat_converter),
     r"landmarks_px: expected shape \(33, 2\), got \(32, 2\)"),
    (lambda: lift_landmarks(np.zeros((33, 2)), np.zeros(3), np.zeros((4, 4)), 0.001, flat_converter),
     r"visibility: expected shape \(33,\), got \(3,\)"),
    (lambda: LiftConfig(patch_radius_px=-1), r"patch_radius_px: expected an int in \[0, 50\], got -1"),
    (lambda: LiftConfig(edge_tolerance_m=0.0), r"edge_tolerance_m: expected > 0 m, got 0.0"),
    (lambda: _core.Skeleton(user_id=0, positions_m=np.zeros((35, 3)), confidence=np.zeros(34)),
     r"confidence: expected 35 values \(one per row of positions_m\), got 34"),
])
def test_bad_arguments_are_value_errors_naming_them(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_mediapipe_finds_the_marked_joints_at_their_pixels_and_depths_through_openni2(run_capture, tmp_path):
    r = run_capture(offline("""
        from kinfilter.camera_space import FROM_OPENNI2_WORLD
        from kinfilter.mediapipe_source import MediaPipeSkeletonSource
        with capture.open(URI) as s:
            frames = [f for f in (s.read(5.0) for _ in range(3)) if f.color is not None]
            result["shapes"] = [list(frames[0].color.shape), list(frames[0].depth.shape)]
            # A fresh tracker's first frame is a detection: the same image gives the same landmarks.
            with MediaPipeSkeletonSource(s.depth_to_world) as source:
                skeletons = source.skeletons_for(frames[0], timeout_s=5.0)
            with MediaPipeSkeletonSource(s.depth_to_world) as source:
                pixels, visibility = source.landmarks(frames[0].color)
            person = skeletons[0]
            result["count"] = len(skeletons)
            result["positions"] = np.nan_to_num(person.positions_m, nan=-1.0).tolist()
            result["confidence"] = person.confidence.tolist()
            # Back from Kinect v2's camera space to OpenNI2's world, which the converter projects.
            result["on_map"] = [list(s.world_to_depth(p * FROM_OPENNI2_WORLD)) if np.isfinite(p).all() else None
                                for p in person.positions_m]
            result["pixels"] = pixels.tolist()
            result["visibility"] = visibility.tolist()
            result["depth"] = frames[0].depth.tolist()
    """), URI=scene_uri(tmp_path))
    assert r["shapes"] == [[512, 512, 3], [512, 512]]
    assert r["count"] == 1
    profile = _core.profile("blazepose")
    depth_mm = np.array(r["depth"])
    np.testing.assert_array_equal(depth_mm, astronaut_scene.depth_map_mm())
    for joint, (x_mark, y_mark) in astronaut_scene.MARKED_PX.items():
        i = profile.joint_index(joint)
        x_px, y_px, depth_m = r["on_map"][i]
        assert np.hypot(x_px - x_mark, y_px - y_mark) <= 15.0, (joint, (x_px, y_px), (x_mark, y_mark))
        # The lifted point lies on the map's surface at its own pixel, and that is the person's
        # depth at the mark: hers changes by at most 0.5 mm a pixel there, 7.5 mm over 15 pixels.
        assert depth_m * 1000 == pytest.approx(depth_mm[int(round(y_px)), int(round(x_px))], abs=1.0), joint
        assert depth_m * 1000 == pytest.approx(astronaut_scene.person_mm(x_mark), abs=10.0), joint
        # On one surface the whole patch is valid: the confidence is MediaPipe's visibility.
        assert r["confidence"][i] == pytest.approx(r["visibility"][i]), joint
    for joint in astronaut_scene.HIDDEN:  # behind the helmet: below the filter's gate, Eq. (1)
        assert r["confidence"][profile.joint_index(joint)] < 0.5, joint


def test_mediapipes_set_up_lines_are_held_back_and_nothing_else(tmp_path):
    """What the process itself writes to stderr while MediaPipe sets up (through Python and
    straight to the descriptor) still comes out; MediaPipe's own set-up lines do not."""
    script = tmp_path / "set_up.py"
    script.write_text(
        "import os, sys\n"
        "import numpy as np\n"
        "from kinfilter.mediapipe_source import MediaPipeSkeletonSource\n"
        "source = MediaPipeSkeletonSource(lambda x, y, d: np.array([x, y, d]))\n"
        "print('ours, through Python', file=sys.stderr)\n"
        "os.write(2, b'ours, to the descriptor\\n')\n"
        "assert source.landmarks(np.zeros((64, 64, 3), np.uint8)) is None\n"
        "print('ours, after', file=sys.stderr)\n"
        "source.close()\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stderr.splitlines()
    assert lines == ["ours, through Python", "ours, to the descriptor", "ours, after"], lines
