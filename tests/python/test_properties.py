"""Properties every output pose must have, over random frames and every frame of the real
recordings: finite, the model's bone lengths, joint angles inside the limits, input layout."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import kinfilter
from conftest import ALGORITHM_1
from kinfilter import _core

from conftest import standing_kinect_v2


# Bone lengths come out of square roots of well-scaled sums; 1e-6 m is the bound and
# three orders above their rounding.
LENGTH_TOLERANCE_M = 1e-6
ANGLE_TOLERANCE_RAD = 1e-9

HELD = int(_core.JointFlag.held)
CORRECTED = int(_core.JointFlag.corrected)
LIMITED = int(_core.JointFlag.limited)
OUT_OF_REACH = int(_core.JointFlag.out_of_reach)
COLLISION = int(_core.JointFlag.collision)
DISTRUSTED = int(_core.JointFlag.distrusted)


def check_pose_properties(profile_name, inputs, traj, model, rotation_frame_is_output=False):
    """At the input rate: each pose has the bone lengths the model had at its frame
    (``traj.bone_lengths_m``, learned or fixed) and the model's limits. With
    ``rotation_frame_is_output`` (the "paper" placement, which leaves the shoulders and hips where
    they were), the reported rotation is also recomputed here from the output positions."""
    profile = _core.profile(profile_name)
    assert traj.positions_m.shape[1:] == inputs.shape[1:]
    assert np.isfinite(traj.positions_m).all()
    assert np.isfinite(traj.joint_angles_rad).all()
    for limb_index, limb in enumerate(profile.limbs):
        upper = traj.positions_m[:, limb.middle] - traj.positions_m[:, limb.root]
        lower = traj.positions_m[:, limb.end] - traj.positions_m[:, limb.middle]
        np.testing.assert_allclose(np.linalg.norm(upper, axis=1), traj.bone_lengths_m[:, 2 * limb_index],
                                   atol=LENGTH_TOLERANCE_M)
        np.testing.assert_allclose(np.linalg.norm(lower, axis=1), traj.bone_lengths_m[:, 2 * limb_index + 1],
                                   atol=LENGTH_TOLERANCE_M)
        limits = model.limits(_core.Limb(limb_index))
        plane, elevation, rotation, flexion = traj.joint_angles_rad[:, 4 * limb_index:4 * limb_index + 4].T
        # Recomputed here from the output positions: flexion needs no frame, and elevation only
        # the trunk's axis, which the model does not move.
        cos_flexion = np.einsum("ij,ij->i", upper, lower) / np.linalg.norm(upper, axis=1) / np.linalg.norm(lower, axis=1)
        np.testing.assert_allclose(np.cos(flexion), cos_flexion, atol=1e-7)
        up = traj.positions_m[:, profile.neck] - traj.positions_m[:, profile.pelvis]
        up_norm = np.linalg.norm(up, axis=1, keepdims=True)
        # A trunk never observed has no axis; the core then takes the camera's y as up.
        up = np.where(up_norm > 1e-9, up / np.maximum(up_norm, 1e-300), [0.0, 1.0, 0.0])
        cos_elevation = -np.einsum("ij,ij->i", upper, up) / np.linalg.norm(upper, axis=1)
        np.testing.assert_allclose(np.cos(elevation), cos_elevation, atol=1e-7)
        assert (flexion <= limits.max_flexion_rad + ANGLE_TOLERANCE_RAD).all()
        # Near the pole overhead a higher elevation can be the allowed one (a meridian allowed
        # whole), so the tolerance is tried on both sides.
        assert all(any(limits.elevation_allowed(p, e + d) for d in (-ANGLE_TOLERANCE_RAD, ANGLE_TOLERANCE_RAD))
                   for p, e in zip(plane, elevation))
        internal = np.array([limits.max_rotation_at(e, f, True) for e, f in zip(elevation, flexion)])
        external = np.array([limits.max_rotation_at(e, f, False) for e, f in zip(elevation, flexion)])
        assert (rotation <= internal + ANGLE_TOLERANCE_RAD).all()
        assert (-rotation <= external + ANGLE_TOLERANCE_RAD).all()
        if rotation_frame_is_output:
            bent = flexion > 1e-3  # a stretched limb has no rotation to recompute
            recomputed = axial_rotation(profile, limb_index, traj.positions_m)
            np.testing.assert_allclose(np.exp(1j * rotation[bent]), np.exp(1j * recomputed[bent]), atol=1e-7)


def axial_rotation(profile, limb_index, positions):
    """The proximal bone's axial rotation (internal positive) recomputed from output positions:
    the distal bone about the proximal one, from the neutral bend (forearm forward, shank
    backward) carried by the shortest swing from hanging, in the side frame of the trunk."""
    limb = profile.limbs[limb_index]
    pair = (profile.limbs[0], profile.limbs[1]) if limb_index < 2 else (profile.limbs[2], profile.limbs[3])
    up = positions[:, profile.neck] - positions[:, profile.pelvis]
    up /= np.linalg.norm(up, axis=1, keepdims=True)
    right = positions[:, pair[1].root] - positions[:, pair[0].root]
    right -= np.einsum("ij,ij->i", right, up)[:, None] * up
    right /= np.linalg.norm(right, axis=1, keepdims=True)
    forward = np.cross(up, right)
    out = -right if limb_index % 2 == 0 else right
    axes = np.stack([out, up, forward], axis=1)  # rows: the side frame's axes
    u = np.einsum("tij,tj->ti", axes, positions[:, limb.middle] - positions[:, limb.root])
    f = np.einsum("tij,tj->ti", axes, positions[:, limb.end] - positions[:, limb.middle])
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    f /= np.linalg.norm(f, axis=1, keepdims=True)
    neutral = np.array([0.0, 0.0, 1.0 if limb_index < 2 else -1.0])
    down = np.array([0.0, -1.0, 0.0])
    # Rodrigues: the shortest rotation taking `down` to u, applied to the neutral bend.
    axis = np.cross(down, u)
    sin = np.linalg.norm(axis, axis=1)
    cos = u @ down
    k = axis / np.maximum(sin, 1e-300)[:, None]
    reference = (neutral * cos[:, None] + np.cross(k, neutral) * sin[:, None]
                 + k * (k @ neutral)[:, None] * (1 - cos)[:, None])
    f_perp = f - np.einsum("ij,ij->i", f, u)[:, None] * u
    return np.arctan2(np.einsum("ij,ij->i", u, np.cross(reference, f_perp)),
                      np.einsum("ij,ij->i", reference, f_perp))


@pytest.mark.parametrize("placement", ["paper", "fit", "angles"])
def test_every_keraal_frame(keraal_positions, placement):
    f = kinfilter.Filter("kinect_v2", config={"placement": placement})
    traj = f.filter_sequence(keraal_positions)
    check_pose_properties("kinect_v2", keraal_positions, traj, f._core.model, placement == "paper")


@pytest.mark.parametrize("placement", ["paper", "fit", "angles"])
def test_every_azure_frame_with_its_real_confidence(placement, azure_recording):
    positions, confidence, timestamps = azure_recording
    f = kinfilter.Filter("azure_kinect", config={"placement": placement})
    traj = f.filter_sequence(positions, confidence, timestamps)
    check_pose_properties("azure_kinect", positions, traj, f._core.model)
    np.testing.assert_array_equal(traj.timestamps_s, timestamps)
    # The hands drop to NONE for dozens of frames: those are held, never observed; the model holds
    # others it distrusted.
    wrist = _core.profile("azure_kinect").joint_index("WRIST_LEFT")
    held = (traj.flags[:, wrist] & HELD) != 0
    distrusted = (traj.flags[:, wrist] & DISTRUSTED) != 0
    np.testing.assert_array_equal(held & ~distrusted, confidence[:, wrist] < 0.5)
    assert not (distrusted & (confidence[:, wrist] < 0.5)).any()


# Random frames scatter around the standing Kinect v2 pose, 2.5 m from the camera.
_BASE = standing_kinect_v2()


@st.composite
def noisy_sequences(draw):
    frames = draw(st.integers(1, 6))
    scale = draw(st.sampled_from([0.02, 0.2, 0.6]))
    noise = draw(arrays(np.float64, (frames, 25, 3), elements=st.floats(-1, 1)))
    positions = _BASE[None] + scale * noise
    confidence = draw(arrays(np.float64, (frames, 25), elements=st.sampled_from([0.0, 0.5, 1.0])))
    lost = draw(arrays(np.bool_, (frames, 25)))
    positions[lost & (confidence == 0.0)] = np.nan
    return positions, confidence


@settings(max_examples=300, deadline=None)
@given(noisy_sequences(), st.sampled_from(["paper", "fit", "angles"]), st.sampled_from(["cubic", "linear", "none"]))
def test_random_frames(sequence, placement, interpolation):
    positions, confidence = sequence
    f = kinfilter.Filter("kinect_v2", config={"placement": placement, "interpolation": interpolation})
    traj = f.filter_sequence(positions, confidence)
    check_pose_properties("kinect_v2", positions, traj, f._core.model)


def test_flags_account_for_every_change(keraal_positions):
    """Every joint that moves says so, and in the `paper` placement (all joints tracked here) a
    joint other than an elbow or knee moves only for a reason its flags give."""
    # With every stage, too: `corrected` marks each moved joint, and (every joint tracked here)
    # the joints the model distrusted are held, but for shoulders, which go toward their learned
    # place instead, and the neck and head, which go back between the shoulders.
    traj = kinfilter.Filter("kinect_v2").filter_sequence(keraal_positions)
    moved = np.linalg.norm(traj.positions_m - keraal_positions, axis=2) > 1e-9
    np.testing.assert_array_equal(moved, (traj.flags & CORRECTED) != 0)
    profile = _core.profile("kinect_v2")
    repaired = np.zeros(traj.flags.shape[1], bool)
    repaired[[limb.root for limb in profile.limbs[:2]] + [profile.neck, profile.head]] = True
    distrusted = (traj.flags & DISTRUSTED) != 0
    np.testing.assert_array_equal((traj.flags & HELD) != 0, distrusted & ~repaired)
    for placement in ("fit", "paper"):
        config = dict(ALGORITHM_1, placement=placement)
        traj = kinfilter.Filter("kinect_v2", config=config).filter_sequence(keraal_positions)
        moved = np.linalg.norm(traj.positions_m - keraal_positions, axis=2) > 1e-9
        np.testing.assert_array_equal(moved, (traj.flags & CORRECTED) != 0)
        assert not (traj.flags & HELD).any()
    profile = _core.profile("kinect_v2")
    roots = [limb.root for limb in profile.limbs]
    ends = [limb.end for limb in profile.limbs]
    axial = [profile.joint_index(n) for n in ("SpineBase", "SpineMid", "Neck", "Head", "SpineShoulder")]
    assert not moved[:, roots + axial].any()
    reasons = OUT_OF_REACH | LIMITED | COLLISION
    unexplained = moved[:, ends] & ((traj.flags[:, ends] & reasons) == 0)
    assert not unexplained.any()
    assert moved[:, ends].any()  # the reasons above do occur on these recordings


def test_paper_elbows_move_no_farther_than_the_kinematics_force(keraal_positions):
    """With the shoulder pinned and the wrist on its target, the elbow must lie on the IK circle;
    the filter puts it at the circle's nearest point to the raw elbow unless a limit or a
    collision intervened (its flags then say so)."""
    f = kinfilter.Filter("kinect_v2", config=dict(ALGORITHM_1, placement="paper"))
    traj = f.filter_sequence(keraal_positions)
    profile = f.profile
    for limb_index in (0, 1):
        limb = profile.limbs[limb_index]
        l1, l2 = traj.bone_lengths_m[:, 2 * limb_index], traj.bone_lengths_m[:, 2 * limb_index + 1]
        s = traj.positions_m[:, limb.root]
        w = traj.positions_m[:, limb.end]
        raw_elbow = keraal_positions[:, limb.middle]
        d = np.linalg.norm(w - s, axis=1)
        n = (w - s) / d[:, None]
        along = (l1**2 - l2**2 + d**2) / (2 * d)
        centre = s + along[:, None] * n
        radius = np.sqrt(np.maximum(l1**2 - along**2, 0))
        v = raw_elbow - centre
        axial = np.einsum("ij,ij->i", v, n)
        radial = np.linalg.norm(v - axial[:, None] * n, axis=1)
        forced = np.hypot(axial, radial - radius)
        moved = np.linalg.norm(traj.positions_m[:, limb.middle] - raw_elbow, axis=1)
        free = (traj.flags[:, limb.middle] & (LIMITED | COLLISION)) == 0
        assert free.any()
        np.testing.assert_array_less(moved[free], forced[free] + 1e-6)


# NiTE's 15 joints read off the Kinect v2 recording, so the openni profile runs on real motion.
KINECT_FOR_NITE = ["Head", "SpineShoulder", "ShoulderLeft", "ShoulderRight", "ElbowLeft", "ElbowRight",
                   "WristLeft", "WristRight", "SpineMid", "HipLeft", "HipRight", "KneeLeft", "KneeRight",
                   "AnkleLeft", "AnkleRight"]


def test_every_keraal_frame_through_the_openni_profile(keraal_positions):
    kinect = _core.profile("kinect_v2")
    positions = keraal_positions[:, [kinect.joint_index(n) for n in KINECT_FOR_NITE]]
    f = kinfilter.Filter("openni")
    traj = f.filter_sequence(positions)
    check_pose_properties("openni", positions, traj, f._core.model)


@settings(max_examples=100, deadline=None)
@given(noisy_sequences(), st.sampled_from(["paper", "fit", "angles"]), st.sampled_from(["cubic", "linear", "none"]),
       st.sampled_from([45.0, 100.0]))
def test_random_frames_resampled_between_keyframes(sequence, placement, interpolation, rate_hz):
    """Poses made between keyframes (Algorithm 1, lines 7-11) have the same properties."""
    positions, confidence = sequence
    config = {"placement": placement, "interpolation": interpolation, "output_rate_hz": rate_hz}
    f = kinfilter.Filter("kinect_v2", config=config, learn=False)
    traj = f.filter_sequence(positions, confidence)
    samples = len(traj.timestamps_s)
    fixed = np.tile(f._core.model.bone_lengths_m, (samples, 1))
    resampled = kinfilter.Trajectory(traj.positions_m, traj.joint_angles_rad, traj.flags, traj.timestamps_s, fixed, None)
    check_pose_properties("kinect_v2", np.zeros((samples, 25, 3)), resampled, f._core.model)
