"""The depth check from Python: ``Filter.update(..., depth=kinfilter.DepthImage(...))``, the
``depth_repaired`` flag, and the errors naming the argument. The geometry is the C++ tests'
(tests/cpp/test_depth_check.cpp): the standing pose, its right wrist touching a wall that the
camera sees, and the tracker's wrist 20 cm nearer along the same ray."""

import numpy as np
import pytest

import kinfilter
from kinfilter import _core

from conftest import standing_kinect_v2

KINECT = _core.profile("kinect_v2")
WRIST = KINECT.joint_index("WristRight")
RIGHT_HAND = [KINECT.joint_index(n) for n in ("HandRight", "HandTipRight", "ThumbRight")]
FRAMES = 20  # enough identical frames for the spline's delay and the smoother's span
CAMERA = kinfilter.DepthIntrinsics.from_field_of_view(320, 240, 1.0, 0.75)
DEPTH_REPAIRED = int(_core.JointFlag.depth_repaired)
# Nearer than any joint's allowance (the torso's half depth, 111 mm at 1.70 m), and as wide.
PART_M = 0.12


def bones(pose):
    return [float(np.linalg.norm(pose[b] - pose[a])) for a, b in KINECT.modelled_bones]


def wrist_radius_m(pose) -> float:
    """The wrist's allowance: the larger of the forearm's and the hand's collision radii."""
    shapes = _core.SelfCollision(KINECT, _core.BodyModel.from_lengths(bones(pose)), _core.CollisionConfig())
    return max(shapes.radius_m("forearm_right"), shapes.radius_m("hand_right"))


def scene():
    truth = standing_kinect_v2()
    wall_m = round(truth[WRIST, 2] + wrist_radius_m(truth), 3)
    truth[WRIST] *= (wall_m - wrist_radius_m(truth)) / truth[WRIST, 2]
    depth = np.full((CAMERA.height_px, CAMERA.width_px), round(wall_m * 1000), np.uint16)
    v, u = np.mgrid[0:CAMERA.height_px, 0:CAMERA.width_px]
    for j in range(KINECT.joint_count):
        if j == WRIST or j in RIGHT_HAND:
            continue
        pu, pv, z = CAMERA.world_to_depth(truth[j])
        disc = np.hypot(u - pu, v - pv) <= PART_M * CAMERA.fx_px / z + 1
        depth[disc] = np.minimum(depth[disc], round((z - PART_M) * 1000))
    tracked = truth.copy()
    tracked[WRIST] *= (wall_m - 0.20) / truth[WRIST, 2]
    return truth, tracked, depth, wall_m


def last_pose(filter_, frame, depth=None):
    poses = [filter_.update(frame, t_s=i / 30.0, depth=depth) for i in range(FRAMES)]
    flushed = filter_.flush()
    assert len(flushed.timestamps_s) > 0 and poses[-1] is not None
    return flushed.positions_m[-1], flushed.flags[-1]


def fixed(pose):
    return kinfilter.Filter("kinect_v2", bone_lengths=bones(pose), learn=False)


def test_a_hand_in_front_of_the_wall_the_camera_saw_goes_back_flagged_with_the_arm_valid():
    truth, tracked, depth, wall_m = scene()
    positions, flags = last_pose(fixed(truth), tracked, kinfilter.DepthImage(depth, CAMERA))
    assert positions[WRIST, 2] == pytest.approx(wall_m - wrist_radius_m(truth), abs=1e-3)
    assert flags[WRIST] & DEPTH_REPAIRED
    assert not (np.delete(flags, WRIST) & DEPTH_REPAIRED).any()
    assert not flags[WRIST] & int(_core.JointFlag.limited)
    np.testing.assert_allclose(bones(positions), bones(truth), atol=1e-9)  # the IK's double precision
    truth_positions, _ = last_pose(fixed(truth), truth)
    np.testing.assert_allclose(positions, truth_positions, atol=1e-6)
    # Without the depth map the wrist stays where the tracker put it, in front of the wall.
    unrepaired, unflagged = last_pose(fixed(truth), tracked)
    assert unrepaired[WRIST, 2] < wall_m - 0.1 and not unflagged[WRIST] & DEPTH_REPAIRED


@pytest.mark.parametrize("what", ["occluded", "hole"])
def test_an_occluded_hand_and_a_hole_are_left_alone(what):
    truth, tracked, depth, _ = scene()
    u, v, _ = (round(c) for c in CAMERA.world_to_depth(tracked[WRIST]))
    # Something 1.2 m from the camera in front of the hand, or no depth there.
    depth[v - 12:v + 13, u - 12:u + 13] = 1200 if what == "occluded" else 0
    positions, flags = last_pose(fixed(truth), tracked, kinfilter.DepthImage(depth, CAMERA))
    alone, alone_flags = last_pose(fixed(truth), tracked)
    np.testing.assert_array_equal(positions, alone)
    np.testing.assert_array_equal(flags, alone_flags)


def test_bad_depth_input_is_refused_naming_it_and_leaves_the_filter_as_it_was():
    truth, tracked, depth, _ = scene()
    with pytest.raises(ValueError, match=r"^depth_mm: expected dtype uint16 \(millimetres, 0 = no depth\), got float64$"):
        kinfilter.DepthImage(depth / 1000.0, CAMERA)
    with pytest.raises(ValueError, match=r"^depth_mm: expected shape \(240, 320\), got \(24, 32\)$"):
        kinfilter.DepthImage(depth[:24, :32], CAMERA)
    with pytest.raises(ValueError, match=r"^depth_mm: expected a \(height_px, width_px\) uint16 array"):
        kinfilter.DepthImage(None, CAMERA)
    with pytest.raises(ValueError, match=r"^intrinsics\.fx_px = 0, expected pixels in \(0, 1e\+06\]$"):
        kinfilter.DepthIntrinsics(width_px=320, height_px=240, fx_px=0.0, fy_px=300.0, cx_px=160.0, cy_px=120.0)
    with pytest.raises(ValueError, match=r"^vertical_fov_rad = 4, expected a field of view in \(0, pi\) radians$"):
        kinfilter.DepthIntrinsics.from_field_of_view(320, 240, 1.0, 4.0)
    good = kinfilter.DepthImage(depth, CAMERA)
    f, twin = fixed(truth), fixed(truth)
    for i in range(FRAMES):
        with pytest.raises(ValueError, match=r"^depth: expected a kinfilter\.DepthImage .* got ndarray$"):
            f.update(tracked, t_s=i / 30.0, depth=depth)
        got, expected = f.update(tracked, t_s=i / 30.0, depth=good), twin.update(tracked, t_s=i / 30.0, depth=good)
        assert (got is None) == (expected is None)
        if got is not None:
            np.testing.assert_array_equal(got.positions_m, expected.positions_m)
            np.testing.assert_array_equal(got.flags, expected.flags)


def test_a_depth_image_keeps_the_callers_pixels_without_a_copy():
    _, _, depth, _ = scene()
    frame = kinfilter.DepthImage(depth, CAMERA)
    assert np.shares_memory(frame.depth_mm, depth)
    assert frame.intrinsics.width_px == 320 and frame.intrinsics.fx_px == pytest.approx(160 / np.tan(0.5))


def test_every_body_of_a_multi_filter_is_checked_and_bad_depth_changes_nothing():
    _, tracked, depth, wall_m = scene()
    multi = kinfilter.MultiFilter("kinect_v2", config={"height_m": 1.70})
    with pytest.raises(ValueError, match=r"^depth: expected a kinfilter\.DepthImage .* got ndarray$"):
        multi.update([(3, tracked, None)], 0.0, depth=depth)
    assert len(multi) == 0  # refused before any body was made
    good = kinfilter.DepthImage(depth, CAMERA)
    poses = [multi.update([(3, tracked, None)], i / 30.0, depth=good) for i in range(FRAMES)]
    assert poses[-1][3][-1].flags[WRIST] & DEPTH_REPAIRED
    # Back by the wall (this body's learner, which reads the tracker's joints, still has its say).
    assert poses[-1][3][-1].positions_m[WRIST, 2] > wall_m - 0.05
