"""Self-collision through the bindings: the knobs, and the property that no two checked
(non-adjacent) segments of an output pose interpenetrate, on random and on real frames."""


import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import derived
import kinfilter
from conftest import ALGORITHM_1
from kinfilter import _core
from kinfilter.config import Config

from conftest import standing_kinect_v2


TOLERANCE_M = 1e-3
KINECT = _core.profile("kinect_v2")


def collision_model(config: Config, height_m: float = 1.70) -> "_core.SelfCollision":
    return _core.SelfCollision(KINECT, _core.BodyModel.from_height(height_m), config.core().collision)


def worst_penetration_m(model, positions: np.ndarray) -> float:
    return max(model.max_penetration_m(p) for p in positions)


def worst_learned_penetration_m(profile, config: Config, traj) -> float:
    """The deepest penetration of each pose, measured with the shapes of its own frame's learned
    bone lengths (the learner resizes the model while it learns)."""
    lengths, frame_model = np.unique(traj.bone_lengths_m, axis=0, return_inverse=True)
    worst = 0.0
    for i, row in enumerate(lengths):
        model = _core.SelfCollision(profile, _core.BodyModel.from_lengths(list(row)), config.core().collision)
        worst = max(worst, worst_penetration_m(model, traj.positions_m[frame_model.ravel() == i]))
    return worst


def test_the_knobs_reach_the_core_and_default_from_it():
    config = Config(collision_clearance_m=0.02, collision_arm_leg=False, collision_radius_scale=0.8)
    core = config.core()
    assert core.collision.clearance_m == 0.02
    assert core.collision.arm_leg is False
    assert Config().collision_enabled is _core.FilterConfig().collision.enabled
    assert "clearance_m=0.02" in repr(core)
    model = collision_model(config)
    assert not model.checks("hand_left", "thigh_left")
    assert model.checks("hand_left", "torso")
    assert model.radius_m("head") == pytest.approx(0.8 * collision_model(Config()).radius_m("head"))


@pytest.mark.parametrize(
    "field, value, pattern",
    [
        ("collision_clearance_m", -0.01, r"config\.collision\.clearance_m = -0\.01, expected metres in \[0, 0\.1\]"),
        ("collision_radius_scale", 3.0, r"config\.collision\.radius_scale = 3, expected a factor in \[0\.25, 2\]"),
    ],
)
def test_bad_knobs_are_value_errors_naming_the_field(field, value, pattern):
    with pytest.raises(ValueError, match=pattern):
        Config(**{field: value})


def test_unknown_segment_is_a_key_error():
    with pytest.raises(KeyError, match="unknown segment 'tail'.*head"):
        collision_model(Config()).radius_m("tail")


def test_mesh_arguments_are_checked():
    model = collision_model(Config())
    with pytest.raises(ValueError, match=r"vertices_m: expected shape \(N, 3\), got \(4, 2\)"):
        model.set_segment_mesh("head", np.zeros((4, 2)), np.zeros((1, 3), int))
    with pytest.raises(ValueError, match=r"triangles: expected vertex indices in \[0, 3\]"):
        model.set_segment_mesh("head", np.zeros((4, 3)), np.array([[0, 1, 7]]))


def test_the_filter_stage_removes_the_penetrations_of_the_raw_recording(keraal_positions):
    model = collision_model(Config())
    raw = worst_penetration_m(model, keraal_positions)
    assert raw > 0.02  # hands and forearms inside the thighs as the Kinect reports them
    off = kinfilter.Filter("kinect_v2", config={"collision_enabled": False}, learn=False).filter_sequence(
        keraal_positions)
    assert worst_penetration_m(model, off.positions_m) > 0.02
    on = kinfilter.Filter("kinect_v2").filter_sequence(keraal_positions)
    assert worst_learned_penetration_m(KINECT, Config(), on) <= TOLERANCE_M
    moved = (on.flags & int(_core.JointFlag.collision)) != 0
    assert moved.any()


def test_every_output_pose_of_the_keraal_recordings_is_free_of_penetration(keraal_positions):
    traj = kinfilter.Filter("kinect_v2").filter_sequence(keraal_positions)
    assert worst_learned_penetration_m(KINECT, Config(), traj) <= TOLERANCE_M


@pytest.mark.parametrize("interpolation, rate_hz", [("cubic", 100.0), ("linear", 60.0)])
def test_every_interpolated_pose_of_the_keraal_recordings_is_free_of_penetration(
    keraal_positions, interpolation, rate_hz
):
    """Fixed lengths: a sample between keyframes is solved with the model of the newest frame."""
    config = Config(interpolation=interpolation, output_rate_hz=rate_hz)
    traj = kinfilter.Filter("kinect_v2", config=config, learn=False).filter_sequence(keraal_positions)
    assert len(traj.positions_m) > len(keraal_positions)
    assert worst_penetration_m(collision_model(config), traj.positions_m) <= TOLERANCE_M


def test_every_output_pose_of_the_azure_recording_is_free_of_penetration(azure_recording):
    positions, confidence, _ = azure_recording
    profile = _core.profile("azure_kinect")
    traj = kinfilter.Filter("azure_kinect").filter_sequence(positions, confidence=confidence)
    assert worst_learned_penetration_m(profile, Config(), traj) <= TOLERANCE_M


STANDING = standing_kinect_v2()
# The trunk's joints: pelvis, spine, neck, head, shoulders, hips. The random frames keep the trunk
# tracked and within 5 cm of the standing pose, and throw the limbs about freely. A trunk never
# tracked has no geometry to keep apart (every joint sits at one point), and one torn apart (a hip
# at chest height) can leave a limb no valid pose at all: the limbs are solved one after another,
# each avoiding those before it (a limb left without one first again), not searched jointly.
TRUNK = [KINECT.joint_index(n) for n in ("SpineBase", "SpineMid", "Neck", "Head", "SpineShoulder",
                                         "ShoulderLeft", "ShoulderRight", "HipLeft", "HipRight")]


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    offsets=hnp.arrays(np.float64, (4, 25, 3), elements=st.floats(-0.35, 0.35)),
    confidence=hnp.arrays(np.float64, (4, 25), elements=st.sampled_from([0.0, 0.5, 1.0])),
    height_m=st.floats(1.4, 2.0),
)
def test_no_output_pose_of_random_frames_interpenetrates(offsets, confidence, height_m):
    """Four frames, every limb joint thrown up to 35 cm off a standing pose, with random tracking
    states; outputs at 90 Hz, so interpolated poses are checked as well as keyframes."""
    offsets = offsets.copy()
    offsets[:, TRUNK] *= 0.05 / 0.35
    confidence = confidence.copy()
    confidence[:, TRUNK] = 1.0
    config = Config(output_rate_hz=90.0, height_m=height_m)
    traj = kinfilter.Filter("kinect_v2", config=config, learn=False).filter_sequence(
        STANDING + offsets, confidence=confidence
    )
    assert len(traj.positions_m) > 0
    model = collision_model(config, height_m)
    assert worst_penetration_m(model, traj.positions_m) <= TOLERANCE_M


def test_a_switch_that_is_not_a_bool_is_a_value_error():
    with pytest.raises(ValueError, match=r"config\.collision_arm_arm = 'no', expected true or false"):
        Config(collision_arm_arm="no")


def _slab(front_m: float, back_m: float) -> tuple:
    """A box mesh in the torso's frame (x right, y forward, z up from the pelvis joint)."""
    lo, hi = np.array([-0.2, back_m, 0.0]), np.array([0.2, front_m, 0.5])
    corners = np.array([[(hi if i & b else lo)[k] for k, b in enumerate((1, 2, 4))] for i in range(8)])
    faces = np.array([[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
                      [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]])
    return corners, faces


def test_a_torso_mesh_is_used_by_the_filter_and_its_batch_runs(keraal_positions):
    """A torso mesh reaching 35 cm in front of the spine (where the KERAAL hands are) must push
    the hands out of it, in streaming and in filter_sequence alike."""
    vertices, triangles = _slab(front_m=0.35, back_m=-0.1)
    plain = _core.PoseFilter(KINECT, _core.BodyModel.from_height(1.70), Config().core())
    meshed = _core.PoseFilter(KINECT, _core.BodyModel.from_height(1.70), Config().core())
    meshed.set_segment_mesh("torso", vertices, triangles)
    with pytest.raises(KeyError, match="unknown segment"):
        meshed.set_segment_mesh("tail", vertices, triangles)
    model = meshed.collision
    before = plain.filter_sequence(keraal_positions)["positions_m"]
    after = meshed.filter_sequence(keraal_positions)["positions_m"]
    assert worst_penetration_m(model, before) > 0.02
    assert worst_penetration_m(model, after) <= TOLERANCE_M
    streamed = [p.positions_m for frame in keraal_positions for p in meshed.update(frame)]
    streamed += [p.positions_m for p in meshed.flush()]
    np.testing.assert_allclose(np.array(streamed), after, atol=1e-12)


def _turned(pose: np.ndarray, degrees: float) -> np.ndarray:
    """The pose turned about the vertical through its pelvis joint (2.5 m from the camera)."""
    a = np.radians(degrees)
    rotation = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    centre = np.array([0.0, 0.0, 2.5])
    return (pose - centre) @ rotation.T + centre


def test_a_shank_driven_through_the_trunk_is_kept_out_of_it():
    """A knee raised toward the chest with the ankle reported inside the trunk."""
    model = collision_model(Config())
    assert model.checks("shank_right", "torso") and model.checks("thigh_right", "head")
    frame = STANDING.copy()
    frame[KINECT.joint_index("KneeRight")] = (0.1, 0.3, 2.15)
    frame[KINECT.joint_index("AnkleRight")] = (0.1, 0.3, 2.55)
    frame[KINECT.joint_index("FootRight")] = (0.1, 0.28, 2.6)
    traj = kinfilter.Filter("kinect_v2", config=dict(ALGORITHM_1, interpolation="none"), learn=False).filter_sequence(
        np.stack([STANDING, frame]))
    assert model.max_penetration_m(frame) > 0.05
    assert worst_penetration_m(model, traj.positions_m) <= TOLERANCE_M
    assert traj.flags[1, KINECT.joint_index("AnkleRight")] & int(_core.JointFlag.collision)


@pytest.mark.parametrize("degrees", [75.0, 90.0, 105.0])
def test_a_hand_hidden_behind_a_turned_trunk_stays_behind(degrees):
    """Turned away from the camera (Fig. 8): the far hand, hidden behind the trunk, is reported
    inside it, at the point of its camera ray nearest the trunk's centre, with confidence 0.5;
    it must come out on the far side again."""
    wrist, hand = KINECT.joint_index("WristLeft"), KINECT.joint_index("HandLeft")
    behind = STANDING.copy()
    behind[KINECT.joint_index("ElbowLeft")] = (-0.26, 0.2, 2.5)
    behind[wrist] = (-0.28, 0.15, 2.45)
    behind[hand] = (-0.27, 0.12, 2.42)
    first = _turned(behind, degrees)
    hidden = first.copy()
    centre = 0.5 * (first[KINECT.pelvis] + first[KINECT.neck])
    for joint in (wrist, hand):
        ray = hidden[joint] / np.linalg.norm(hidden[joint])
        hidden[joint] = ray * (ray @ centre)  # the tracker's depth: inside the trunk
    confidence = np.ones((2, 25))
    confidence[1, [wrist, hand]] = 0.5
    traj = kinfilter.Filter("kinect_v2", config=dict(ALGORITHM_1, interpolation="none"), learn=False).filter_sequence(
        np.stack([first, hidden]), confidence=confidence)
    trunk_distance = np.linalg.norm(centre)
    assert np.linalg.norm(first[wrist]) > trunk_distance + 0.1  # behind to begin with
    assert np.linalg.norm(traj.positions_m[1, wrist]) > trunk_distance
    assert traj.flags[1, wrist] & int(_core.JointFlag.collision)


AZURE = _core.profile("azure_kinect")


def test_a_torn_pelvis_leaves_the_second_leg_a_valid_pose_nearest_its_target():
    """Spoiled Azure Kinect frames (a teleported right hip, smoothed into a pelvis torn 40 cm wide
    and turned over): the left leg, placed first, fills the right leg's target, its previous pose,
    its hanging pose and every raised stretched one; the right leg must still find a valid pose,
    not hang through the left shank (41 mm deep)."""
    config = Config(interpolation="cubic", placement="fit", stand_in_mode="predict")
    f = kinfilter.Filter("azure_kinect", config, learn=False)
    torn = derived.LEGS_TORN.make()
    out = [f.update(p, c, t) for p, c, t in zip(*torn)]
    positions = np.array([pose.positions_m for pose in out if pose is not None] + list(f.flush().positions_m))
    model = _core.SelfCollision(AZURE, f._core.model, config.core().collision)
    assert len(positions) == len(torn[2])
    assert worst_penetration_m(model, positions) <= TOLERANCE_M


def test_crossed_knees_leave_the_second_leg_a_valid_pose():
    """Spoiled Azure Kinect frames whose knees the stand-ins cross: the right thigh must not stay
    10 mm inside the left one."""
    config = Config(interpolation="cubic", placement="paper", stand_in_mode="predict")
    lengths = list(derived.LEGS_CROSSED_BONE_LENGTHS_M)
    traj = kinfilter.Filter("azure_kinect", config, lengths, learn=False).filter_sequence(*derived.LEGS_CROSSED.make())
    model = _core.SelfCollision(AZURE, _core.BodyModel.from_lengths(lengths), config.core().collision)
    assert worst_penetration_m(model, traj.positions_m) <= TOLERANCE_M
    leg = AZURE.limbs[int(_core.Limb.leg_right)]
    assert (traj.flags[:, leg.end] & int(_core.JointFlag.collision)).any()


def test_a_hip_thrown_against_the_other_thigh_is_placed_first():
    """Spoiled KERAAL frames (CTK): a teleported right hip, held by its stand-in, ends next to
    the left knee, and no pose of the right leg clears the left leg placed before it; the legs
    go again in the other order, and the right shank must not stay 69 mm inside the left thigh."""
    spoiled = derived.TORN_HIP.make()
    config = Config(interpolation="linear", placement="paper", stand_in_mode="predict")
    f = kinfilter.Filter("kinect_v2", config, learn=False)
    out = [f.update(p, c, t) for p, c, t in zip(*spoiled)]
    traj = f.flush()
    positions = np.array([pose.positions_m for pose in out if pose is not None] + list(traj.positions_m))
    flags = np.array([pose.flags for pose in out if pose is not None] + list(traj.flags))
    assert len(positions) == len(spoiled[2])
    assert worst_penetration_m(_core.SelfCollision(KINECT, f._core.model, config.core().collision), positions) <= TOLERANCE_M
    knee = KINECT.limbs[int(_core.Limb.leg_right)].middle
    assert (flags[:, knee] & int(_core.JointFlag.collision)).any()
