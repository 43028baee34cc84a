"""The Python surface of the filter: names, shapes, errors and the streaming/batch contract."""

import numpy as np
import pytest

import kinfilter
from kinfilter import _core


def test_filter_sequence_keeps_the_layout_and_timestamps(keraal_positions):
    f = kinfilter.Filter("kinect_v2")
    traj = f.filter_sequence(keraal_positions)
    frames = len(keraal_positions)
    assert traj.positions_m.shape == keraal_positions.shape
    assert traj.flags.shape == (frames, 25)
    assert traj.joint_angles_rad.shape == (frames, len(kinfilter.Filter.joint_angle_names))
    np.testing.assert_allclose(traj.timestamps_s, np.arange(frames) / 30.0)


def test_streaming_equals_batch_and_shows_the_delay(keraal_positions):
    f = kinfilter.Filter("kinect_v2")
    batch = f.filter_sequence(keraal_positions[:40])
    poses = [f.update(frame, t_s=k / 30.0) for k, frame in enumerate(keraal_positions[:40])]
    assert poses[0] is None and poses[1] is None  # cubic spline: two frames of delay
    assert poses[2].t_s == 0.0
    tail = f.flush()
    streamed = np.concatenate([np.array([p.positions_m for p in poses[2:]]), tail.positions_m])
    np.testing.assert_allclose(streamed, batch.positions_m, atol=1e-12)


def test_unknown_profile_is_a_value_error_listing_the_known_ones():
    with pytest.raises(ValueError, match="unknown skeleton profile 'kinect_v3'.*kinect_v2"):
        kinfilter.Filter("kinect_v3")


def test_unknown_joint_name_is_a_key_error():
    with pytest.raises(KeyError, match="Elbow"):
        _core.profile("openni").joint_index("Elbow")


def test_a_limbs_limits_are_asked_by_limb_or_by_its_index():
    model = _core.BodyModel.from_height(1.7)
    limbs = list(_core.Limb.__members__.values())
    assert [limb.name for limb in limbs] == _core.limb_names()
    for index, limb in enumerate(limbs):
        expected = model.arm_limits if limb.name.startswith("arm") else model.leg_limits
        assert int(limb) == index
        assert model.limits(limb).max_elevation_rad == expected.max_elevation_rad
        assert model.limits(index).max_elevation_rad == expected.max_elevation_rad
    with pytest.raises(IndexError, match=r"limb = 4, expected an index in \[0, 4\)"):
        model.limits(4)


@pytest.mark.parametrize(
    "kwargs, pattern",
    [
        ({"positions": np.zeros((24, 3))}, r"positions: expected shape \(25, 3\)"),
        ({"positions": np.zeros((25, 2))}, r"positions: expected shape \(25, 3\), got \(25, 2\)"),
        ({"positions": np.zeros((25, 3), complex)}, "positions: expected a real numeric array"),
        ({"confidence": np.full(25, 1.5)}, r"confidence\[0\] \(SpineBase\) = 1.5, expected a value in \[0, 1\]"),
        ({"confidence": np.ones(3)}, r"confidence: expected shape \(25,\)"),
    ],
)
def test_bad_frames_name_the_argument_and_change_nothing(keraal_positions, kwargs, pattern):
    f = kinfilter.Filter("kinect_v2", config={"interpolation": "none"})
    reference = kinfilter.Filter("kinect_v2", config={"interpolation": "none"})
    f.update(keraal_positions[0], t_s=0.0)
    reference.update(keraal_positions[0], t_s=0.0)
    args = {"positions": keraal_positions[1], "t_s": 0.1, **kwargs}
    with pytest.raises(ValueError, match=pattern):
        f.update(**args)
    np.testing.assert_array_equal(
        f.update(keraal_positions[2], t_s=0.2).positions_m,
        reference.update(keraal_positions[2], t_s=0.2).positions_m,
    )


def test_non_increasing_timestamps_are_rejected(keraal_positions):
    f = kinfilter.Filter("kinect_v2")
    f.update(keraal_positions[0], t_s=1.0)
    with pytest.raises(ValueError, match=r"t_s = 1, expected a time after the previous frame's 1 s"):
        f.update(keraal_positions[1], t_s=1.0)


def test_non_finite_joints_are_missing_not_errors(keraal_positions):
    frames = keraal_positions[:20].copy()
    frames[5:9, 10] = np.nan  # WristRight lost for four frames
    frames[0, 3] = np.inf
    traj = kinfilter.Filter("kinect_v2").filter_sequence(frames)
    assert np.isfinite(traj.positions_m).all()
    assert (traj.flags[5:9, 10] & int(_core.JointFlag.held)).all()


def test_invalid_config_names_the_field():
    with pytest.raises(ValueError, match=r"config.confidence_threshold = 2"):
        kinfilter.Filter("kinect_v2", config={"confidence_threshold": 2.0})
    with pytest.raises(ValueError, match=r"config.placement = 'elastic'"):
        kinfilter.Filter("kinect_v2", config={"placement": "elastic"})
    with pytest.raises(ValueError, match=r"unknown field\(s\) \['smoothing'\]"):
        kinfilter.Filter("kinect_v2", config={"smoothing": 0.5})


def test_bone_lengths_by_name_are_used_exactly(keraal_positions):
    lengths = dict(zip(kinfilter.Filter.bone_names, [0.28, 0.24, 0.29, 0.25, 0.42, 0.41, 0.43, 0.40]))
    f = kinfilter.Filter("kinect_v2", bone_lengths=lengths, learn=False)
    assert f.bone_lengths_m == pytest.approx(lengths)
    traj = f.filter_sequence(keraal_positions)
    forearm = np.linalg.norm(traj.positions_m[:, 10] - traj.positions_m[:, 9], axis=1)
    np.testing.assert_allclose(forearm, 0.25, atol=1e-9)
    with pytest.raises(KeyError, match="missing"):
        kinfilter.Filter("kinect_v2", bone_lengths={"forearm_left": 0.25})


def test_requested_output_rate_resamples_through_the_model(keraal_positions):
    f = kinfilter.Filter("kinect_v2", config={"output_rate_hz": 60.0}, learn=False)
    traj = f.filter_sequence(keraal_positions)
    frames = len(keraal_positions)
    expected = np.arange(0.0, (frames - 1) / 30.0 + 1e-9, 1 / 60.0)
    np.testing.assert_allclose(traj.timestamps_s, expected, atol=1e-12)
    between = (traj.flags[:, 10] & int(_core.JointFlag.interpolated)) != 0
    assert between.sum() == len(expected) - frames  # every other sample lies between keyframes
    forearm = np.linalg.norm(traj.positions_m[:, 10] - traj.positions_m[:, 9], axis=1)
    np.testing.assert_allclose(forearm, f.bone_lengths_m["forearm_right"], atol=1e-9)


def test_fit_moves_a_shoulder_no_more_than_its_bound_even_with_an_object_in_the_hand(keraal_positions):
    frames = keraal_positions.copy()
    forearm = frames[100:105, 10] - frames[100:105, 9]
    frames[100:105, 10] += 0.5 * forearm / np.linalg.norm(forearm, axis=1, keepdims=True)  # Fig. 4d
    # Algorithm 1's stages alone: the model's observation tests would distrust the stretched arm
    # (below), and the smoother moves the trunk's joints by design.
    config = kinfilter.Config(trust_enabled=False, smoother_span_s=0.0)
    traj = kinfilter.Filter("kinect_v2", config).filter_sequence(frames)
    for shoulder in (4, 8):
        moved = np.linalg.norm(traj.positions_m[:, shoulder] - frames[:, shoulder], axis=1)
        assert moved.max() <= config.fit_max_root_shift_m + 1e-9
    assert (traj.flags[100:105, 10] & int(_core.JointFlag.out_of_reach)).all()


def test_the_model_distrusts_an_arm_stretched_by_an_object_in_the_hand(keraal_positions):
    frames = keraal_positions.copy()
    forearm = frames[100:105, 10] - frames[100:105, 9]
    frames[100:105, 10] += 0.5 * forearm / np.linalg.norm(forearm, axis=1, keepdims=True)
    distrusted = int(_core.JointFlag.distrusted)
    flags = kinfilter.Filter("kinect_v2").filter_sequence(frames).flags[:, 10]
    assert (flags[100:105] & distrusted).all()
    off = kinfilter.Filter("kinect_v2", {"trust_enabled": False}).filter_sequence(frames).flags[:, 10]
    assert not (off & distrusted).any()


def test_coordinates_beyond_any_camera_are_missing_joints(keraal_positions):
    frames = keraal_positions[:30].copy()
    frames[10:14, 10] = 1e200  # a tracker's garbage: finite, but no place
    frames[3, 0] = -1e4
    traj = kinfilter.Filter("kinect_v2").filter_sequence(frames)
    assert np.isfinite(traj.positions_m).all() and np.isfinite(traj.joint_angles_rad).all()
    assert (traj.flags[10:14, 10] & int(_core.JointFlag.held)).all()


def test_the_default_clock_is_the_batch_clock_exactly(keraal_positions):
    f = kinfilter.Filter("kinect_v2", config={"interpolation": "none"})
    streamed = [f.update(frame).t_s for frame in keraal_positions]
    batch = f.filter_sequence(keraal_positions).timestamps_s
    np.testing.assert_array_equal(streamed, batch)


def test_streaming_refuses_an_output_rate_it_would_not_give(keraal_positions):
    f = kinfilter.Filter("kinect_v2", config={"output_rate_hz": 60.0})
    with pytest.raises(ValueError, match=r"config.output_rate_hz = 60.0: a requested output rate applies to filter_sequence"):
        f.update(keraal_positions[0])
    assert len(f.filter_sequence(keraal_positions[:10]).timestamps_s) == 19


@pytest.mark.parametrize(
    "kwargs, error, pattern",
    [
        ({"timestamps": np.array([0.0, 0.1, 0.1, 0.3])}, ValueError,
         r"timestamps\[2\] = 0.1, expected a finite time in seconds after timestamps\[1\] = 0.1"),
        ({"timestamps": np.zeros(3)}, ValueError, r"timestamps: expected shape \(4,\), got \(3,\)"),
        ({"confidence": np.ones((4, 24))}, ValueError, r"confidence: expected shape \(4, 25\), got \(4, 24\)"),
    ],
)
def test_bad_sequences_name_the_argument(keraal_positions, kwargs, error, pattern):
    with pytest.raises(error, match=pattern):
        kinfilter.Filter("kinect_v2").filter_sequence(keraal_positions[:4], **kwargs)


@pytest.mark.parametrize(
    "kwargs, pattern",
    [
        ({"profile": 3}, r"profile: expected a profile name \(azure_kinect, blazepose, kinect_v2, openni\), got 3"),
        ({"config": "fit"}, r"config: expected a Config, a mapping of its fields or None, got str"),
        ({"bone_lengths": "abc"}, r"bone_lengths: expected a mapping by bone name or a sequence of 8 lengths"),
        ({"bone_lengths": [0.3] * 7 + ["x"]}, r"bone_lengths\['shank_right'\] = 'x', expected a length in metres"),
        ({"bone_lengths": [0.3] * 7 + [5.0]}, r"bone_lengths\['shank_right'\] = 5.0, expected metres in"),
        ({"floor_plane": "abcd"}, r"floor_plane: expected 4 finite numbers"),
    ],
)
def test_bad_filter_arguments_name_themselves(kwargs, pattern):
    arguments = {"profile": "kinect_v2", **kwargs}
    with pytest.raises(ValueError, match=pattern):
        kinfilter.Filter(arguments.pop("profile"), **arguments)


def test_a_boolean_is_not_a_time(keraal_positions):
    with pytest.raises(ValueError, match="t_s: expected a number of seconds or None, got bool"):
        kinfilter.Filter("kinect_v2").update(keraal_positions[0], t_s=True)


def test_the_version_is_the_cmake_projects():
    # One place for the version: CMakeLists.txt's project(), which the package metadata reads.
    import re
    from pathlib import Path

    cmake = (Path(__file__).resolve().parents[2] / "CMakeLists.txt").read_text(encoding="utf-8")
    assert kinfilter.__version__ == re.search(r"project\(kinfilter VERSION ([0-9.]+)", cmake).group(1)


class _CountingCore:
    """The filter's core with every method call it receives counted: the Python-C++ crossings."""

    def __init__(self, core):
        self._core, self.calls = core, []

    def __getattr__(self, name):
        attribute = getattr(self._core, name)
        if not callable(attribute):
            return attribute

        def counted(*args, **kwargs):
            self.calls.append(name)
            return attribute(*args, **kwargs)
        return counted


def test_streaming_calls_the_core_once_a_frame_with_the_learner_on(keraal_positions):
    p = keraal_positions
    reference = kinfilter.Filter("kinect_v2")
    expected = [reference.update(p[k], t_s=k / 30.0) for k in range(40)]
    f = kinfilter.Filter("kinect_v2")
    counting = f._core = _CountingCore(f._core)
    poses = [f.update(p[k], t_s=k / 30.0) for k in range(40)]
    assert counting.calls == ["update"] * 40
    # The learner ran in that one call: the lengths learned, and the poses those of a filter's.
    assert f.bone_lengths_m == reference.bone_lengths_m != kinfilter.Filter("kinect_v2").bone_lengths_m
    for pose, want in zip(poses, expected):
        assert (pose is None) == (want is None)
        if pose is not None:
            assert pose.positions_m.tobytes() == want.positions_m.tobytes()


def test_the_fields_renamed_with_their_units_keep_their_old_names_one_release(keraal_positions):
    f = kinfilter.Filter("kinect_v2")
    trajectory = f.filter_sequence(keraal_positions[:10])
    pose = f.update(keraal_positions[0])
    recording = kinfilter.formats.Recording(keraal_positions[:2], np.ones((2, 25)), np.zeros(2) + [0, 1], "kinect_v2",
                                            tuple(f.joint_names))
    for owner, old, new in [(trajectory, "positions", "positions_m"), (trajectory, "joint_angles", "joint_angles_rad"),
                            (trajectory, "timestamps", "timestamps_s"), (trajectory, "bone_lengths", "bone_lengths_m"),
                            (f, "bone_lengths", "bone_lengths_m"), (recording, "positions", "positions_m"),
                            (recording, "timestamps", "timestamps_s")]:
        with pytest.warns(DeprecationWarning, match=rf"{type(owner).__name__}\.{old} is deprecated .*use \.{new}"):
            value = getattr(owner, old)
        assert value is getattr(owner, new) or value == getattr(owner, new)
    assert pose is None  # the spline's delay; a pose's aliases, on a released one:
    f.update(keraal_positions[1])
    released = f.update(keraal_positions[2])
    with pytest.warns(DeprecationWarning, match=r"Pose\.joint_angles is deprecated"):
        assert released.joint_angles is released.joint_angles_rad
    with pytest.warns(DeprecationWarning, match=r"Pose\.positions is deprecated"):
        assert released.positions is released.positions_m


def test_the_depth_image_keeps_its_old_name_one_release():
    with pytest.warns(DeprecationWarning, match=r"kinfilter\.DepthFrame is deprecated .*use kinfilter\.DepthImage"):
        assert kinfilter.DepthFrame is kinfilter.DepthImage
    with pytest.raises(AttributeError, match="no attribute 'DepthFrames'"):
        kinfilter.DepthFrames
