"""The live paths give the filter the performer, not her mirror image. The core's body axes are
right-handed (cpp/src/place_limbs.cpp: right = the right joint minus the left, up = neck minus
pelvis, forward = up x right), so in a frame that is a rotation of the real world the face of a
person is in front of her body along that forward; in a mirrored frame it is behind. The live
tests' photograph (astronaut_scene) shows a person facing the camera: her nose must lie in front
of her neck, and her forward point toward the camera, raw and filtered, on the depth path (the
OpenNI2 test driver) and on the video path (astronaut_video)."""

import json

import numpy as np

import kinfilter
from kinfilter import _core, camera_space

import astronaut_video
from test_live_video import run_offline
from test_mediapipe_source import offline, scene_uri

PROFILE = _core.profile("blazepose")
FRAMES = 20
# She faces the camera squarely in the photograph; MediaPipe's world landmarks turn her by up to
# some 45 degrees from frame to frame of the video: her forward within 60 degrees of the
# direction to the camera (a mirrored body's points away from it: a cosine near -1).
FACING_COS = 0.5
# The filter's first frames have no data for the pelvis (her hips are at the photograph's lower
# edge, with no depth): up = neck - pelvis means nothing there.
NO_DATA = int(_core.JointFlag.no_data)


def joint(name: str) -> int:
    return PROFILE.joint_index(name)


def facing(positions: np.ndarray, to_camera: np.ndarray) -> tuple:
    """(T, 35, 3) poses: per frame, the nose's offset from the neck along the body's forward
    (metres) and the cosine between forward and ``to_camera`` (T, 3), in the core's convention."""
    p = np.asarray(positions, dtype=np.float64)
    right = p[:, joint("right_shoulder")] - p[:, joint("left_shoulder")]
    up = p[:, joint("neck")] - p[:, joint("pelvis")]
    forward = np.cross(up, right)
    forward /= np.linalg.norm(forward, axis=1, keepdims=True)
    face_m = np.einsum("ij,ij->i", p[:, joint("nose")] - p[:, joint("neck")], forward)
    toward = to_camera / np.linalg.norm(to_camera, axis=1, keepdims=True)
    return face_m, np.einsum("ij,ij->i", forward, toward)


def check_faces_the_camera(positions: np.ndarray, to_camera: np.ndarray, what: str) -> None:
    face_m, toward_cos = facing(positions, to_camera)
    # The nose in front of the midpoint of the shoulders (by 2-3 cm in the depth scene, whose
    # depth map puts her head and shoulders at nearly one depth; 10 cm on the video path).
    assert (face_m > 0.01).all(), (what, face_m, toward_cos)
    assert (toward_cos > FACING_COS).all(), (what, toward_cos)


def test_the_depth_path_gives_her_facing_the_camera_raw_and_filtered(run_capture, tmp_path):
    r = run_capture(offline("""
        from pathlib import Path
        from kinfilter import live
        from kinfilter.mediapipe_source import MediaPipeSkeletonSource
        path = TMP + "/take.oni"
        capture.record(URI, path, FRAMES)
        result["poses"] = live.run(path, out=Path(TMP) / "poses.npz", queue_capacity=4 * FRAMES).status.poses
        raw = []
        with capture.open(path) as s, MediaPipeSkeletonSource(s.depth_to_world) as source:
            for frame in s:
                found = source.skeletons_for(frame, 5.0)
                if found:
                    raw.append(found[0].positions_m.tolist())
        result["raw"] = raw
    """), URI=scene_uri(tmp_path), FRAMES=FRAMES)
    assert r["poses"] >= FRAMES - 1
    raw = np.array(r["raw"])
    assert len(raw) >= FRAMES - 1 and np.isfinite(raw[:, [joint(n) for n in ("nose", "neck")]]).all()
    filtered = kinfilter.read(tmp_path / "poses.npz").positions_m
    placed = (np.load(tmp_path / "poses.npz")["flags"][:, joint("pelvis")] & NO_DATA) == 0
    seen = np.isfinite(raw[:, joint("pelvis")]).all(axis=1)  # the hips' pixels mostly have no depth
    assert placed.sum() >= FRAMES // 2 and seen.sum() >= 1, (placed, seen)
    # The camera is the frame's origin: the direction to it from her neck.
    for what, poses in (("raw", raw[seen]), ("filtered", filtered[placed])):
        check_faces_the_camera(poses, -poses[:, joint("neck")], what)


def test_the_video_path_gives_her_facing_the_camera_raw_and_filtered(tmp_path):
    video = astronaut_video.write_video(tmp_path / "astronaut.avi", FRAMES)
    done = run_offline(f"""
import json
from pathlib import Path
from kinfilter import live, video_capture
from kinfilter.mediapipe_source import MediaPipeSkeletonSource
live.run(video=Path({str(video)!r}), out=Path("poses.npz"))
raw = []
with video_capture.open_video({str(video)!r}) as session, MediaPipeSkeletonSource(depth_to_world=None) as source:
    session.start()
    while (frame := session.read(5.0)) is not None:
        raw.extend(s.positions_m.tolist() for s in source.skeletons_for(frame, 5.0))
print(json.dumps(raw))
""", tmp_path)
    assert done.returncode == 0, done.stderr
    raw = np.array(json.loads(done.stdout.splitlines()[-1]))
    filtered = kinfilter.read(tmp_path / "poses.npz").positions_m
    assert len(raw) == len(filtered) == FRAMES
    # Hip-centred: the camera lies back along the optical axis, -z in the live camera space.
    for what, poses in (("raw", raw), ("filtered", filtered)):
        check_faces_the_camera(poses, np.tile([0.0, 0.0, -1.0], (len(poses), 1)), what)


def test_the_mirrored_depth_image_reads_the_pixel_a_point_was_lifted_from():
    """A point lifted at pixel (u, v) of the camera's map and put in Kinect v2's camera space
    projects, through the depth check's mirrored frame, onto a pixel holding the same depth."""
    rng = np.random.default_rng(7)
    intrinsics = _core.DepthIntrinsics.from_field_of_view(64, 48, 1.0, 0.8)
    depth_mm = rng.integers(500, 4000, size=(48, 64)).astype(np.uint16)
    mirrored = camera_space.depth_image(_core.DepthImage(depth_mm, intrinsics))
    for u_px, v_px in rng.integers(0, [64, 48], size=(20, 2)):
        z_m = depth_mm[v_px, u_px] * 1e-3
        p_m = intrinsics.depth_to_world(float(u_px), float(v_px), z_m) * camera_space.FROM_OPENNI2_WORLD
        u2_px, v2_px, z2_m = mirrored.intrinsics.world_to_depth(p_m)
        np.testing.assert_allclose([u2_px, v2_px, z2_m], [63 - u_px, v_px, z_m], atol=1e-9)
        assert mirrored.depth_mm[v_px, int(round(u2_px))] == depth_mm[v_px, u_px]
    # Kinect v2's camera space is right-handed: the axis signs turn OpenNI2's left-handed world
    # and MediaPipe's right-handed one each by a proper rotation (determinant +1 against theirs).
    assert np.prod(camera_space.FROM_OPENNI2_WORLD) == -1.0 and np.prod(camera_space.FROM_MEDIAPIPE_WORLD) == 1.0


def test_the_view_draws_blazepose_in_kinect_v2s_axes():
    from kinfilter.view import VIEW_COORDINATES

    # Rerun's LUF: x left, y up, z forward, as kinfilter.camera_space gives the live skeletons.
    assert VIEW_COORDINATES["blazepose"] == VIEW_COORDINATES["kinect_v2"] == "LUF"
