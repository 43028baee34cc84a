"""Algorithm 2 and Eq. (3): the limb learner, its height estimate, and its use in the Filter."""

from fractions import Fraction

import numpy as np
import pytest

import kinfilter
from kinfilter import _core
from kinfilter.anthropometry import bone_ratios, contini_lengths
from kinfilter.config import Config
from kinfilter.learner import LimbLearner, estimate_height

PROFILE = _core.profile("kinect_v2")
BONES = kinfilter.Filter.bone_names
J = {name: i for i, name in enumerate(PROFILE.joint_names)}
FOREARM_RIGHT = BONES.index("forearm_right")


def forearm_frames(base_frame: np.ndarray, lengths) -> np.ndarray:
    """Frames of ``base_frame`` whose right forearm has the given lengths exactly: the elbow and
    wrist sit on a line along x at dyadic coordinates, so each distance is computed without
    rounding."""
    frames = np.repeat(base_frame[None], len(lengths), axis=0)
    frames[:, J["ElbowRight"]] = (0.5, 0.0, 2.5)
    frames[:, J["WristRight"]] = 0.0, 0.0, 2.5
    frames[:, J["WristRight"], 0] = 0.5 + np.asarray(lengths)
    return frames


def stream(learner: LimbLearner, positions, confidence=None) -> np.ndarray:
    c = np.ones(positions.shape[:2]) if confidence is None else confidence
    return np.array([learner.update(p, k) for p, k in zip(positions, c)])


def test_running_average_is_eq_3_exactly(keraal_positions):
    # Multiples of 1/64: every running sum is exact, so Eq. (3) in exact arithmetic, rounded
    # once, is what the learner must give.
    lengths = [0.25, 0.296875, 0.234375, 0.265625, 0.3125, 0.28125, 0.25, 0.328125]
    confidence = np.ones((len(lengths), 25))
    confidence[3, J["WristRight"]] = 0.0  # frame 3 is discarded: an unreliable end joint
    config = Config(learn_frames=5, length_prior_weight=0.0)
    frames = forearm_frames(keraal_positions[0], lengths)
    learned = stream(LimbLearner(PROFILE, config), frames, confidence)[:, FOREARM_RIGHT]

    expected, mean, k = [], Fraction(0), 0
    for frame, length in enumerate(lengths):
        if frame != 3 and k < config.learn_frames:
            k += 1
            mean = mean + (Fraction(length) - mean) / k  # Eq. (3)
        expected.append(float(mean))
    assert learned.tolist() == expected
    assert learned[-1] == float(sum(Fraction(v) for v in lengths[:3] + lengths[4:6]) / 5)  # frozen at N
    batch = LimbLearner(PROFILE, config).sequence(frames, confidence)
    assert batch.bone_lengths_m[:, FOREARM_RIGHT].tolist() == expected
    assert np.isnan(batch.observed_lengths_m[3, FOREARM_RIGHT])


def test_relearning_fires_on_a_persistent_change_not_on_a_short_outlier(keraal_positions):
    config = Config(learn_frames=10, relearn_distance_m=0.05, relearn_persist_frames=8, length_prior_weight=0.0)
    # Learned at 0.25; an object in the hand stretches the forearm to 0.40 for 5 frames; back to
    # 0.25; then the limb truly changes, to 0.34375 on average (a new performer), for good.
    lengths = [0.25] * 20 + [0.40] * 5 + [0.25] * 10 + [0.328125, 0.359375] * 15
    frames = forearm_frames(keraal_positions[0], lengths)
    learner = LimbLearner(PROFILE, config)
    streamed = stream(learner, frames)[:, FOREARM_RIGHT]
    change = 35
    fired = change + config.relearn_persist_frames - 1  # the 8th departing frame in a row
    assert learner.relearned == ((fired, "forearm_right"),)
    np.testing.assert_array_equal(streamed[:fired], 0.25)
    # The new learning phase starts from the 8 departed frames, not from the last one alone ...
    assert streamed[fired] == 0.34375
    # ... and goes on to N = 10 frames, then freezes.
    np.testing.assert_array_equal(streamed[fired + 2:], 0.34375)
    batch = LimbLearner(PROFILE, config).sequence(frames, np.ones(frames.shape[:2]))
    assert batch.relearned == learner.relearned
    np.testing.assert_array_equal(batch.bone_lengths_m[:, FOREARM_RIGHT], streamed)
    # With no persistence guard (Algorithm 2 as published) the outlier alone re-learns.
    raw = LimbLearner(PROFILE, Config(learn_frames=10, relearn_distance_m=0.05, relearn_persist_frames=1,
                                      length_prior_weight=0.0))
    stream(raw, frames[:30])
    assert raw.relearned == ((20, "forearm_right"),)


@pytest.mark.parametrize(
    "symmetric, learn_frames, persist_frames, prior_weight",
    [(False, 20, 3, 0.0), (True, 20, 3, 0.0), (False, 5, 8, 0.0), (False, 20, 3, 0.5), (True, 5, 8, 0.3)],
)
def test_batch_and_streaming_lengths_agree_bit_for_bit(keraal_positions, symmetric, learn_frames,
                                                       persist_frames, prior_weight):
    rng = np.random.default_rng(7)
    frames = keraal_positions.copy()
    confidence = rng.choice([0.0, 0.5, 1.0], p=[0.1, 0.1, 0.8], size=frames.shape[:2])
    frames[rng.random(frames.shape[:2]) < 0.03] = np.nan
    # A tight MaxDist and guard make re-learning fire on the Kinect's own noise, to compare it too.
    config = Config(learn_frames=learn_frames, relearn_distance_m=0.02,
                    relearn_persist_frames=persist_frames, symmetric_lengths=symmetric,
                    length_prior_weight=prior_weight)
    learner = LimbLearner(PROFILE, config)
    streamed = stream(learner, frames, confidence)
    batch = LimbLearner(PROFILE, config).sequence(frames, confidence)
    assert len(batch.relearned) > 0
    assert batch.relearned == learner.relearned
    np.testing.assert_array_equal(batch.bone_lengths_m, streamed)
    assert batch.height == learner.height


def test_filter_streaming_uses_the_same_lengths_as_filter_sequence(keraal_positions):
    f = kinfilter.Filter("kinect_v2", config={"learn_frames": 15})
    traj = f.filter_sequence(keraal_positions)
    per_frame, poses = [], []
    for k, frame in enumerate(keraal_positions):
        poses.append(f.update(frame, t_s=k / 30.0))
        per_frame.append([f.bone_lengths_m[b] for b in BONES])
    np.testing.assert_array_equal(np.array(per_frame), traj.bone_lengths_m)
    streamed = np.concatenate([np.array([p.positions_m for p in poses[2:]]), f.flush().positions_m])
    np.testing.assert_array_equal(streamed, traj.positions_m)


def test_the_prior_weight_blends_eq_3_with_contini_lengths_of_the_height(keraal_positions):
    confidence = np.ones(keraal_positions.shape[:2])
    tracker = LimbLearner(PROFILE, Config(length_prior_weight=0.0)).sequence(keraal_positions, confidence)
    blended = LimbLearner(PROFILE, Config(length_prior_weight=0.25)).sequence(keraal_positions, confidence)
    # From the first frame on, with the height estimated so far: no length steps when the
    # initialisation phase ends and H stops moving.
    prior = bone_ratios() * blended.heights_m[:, None]
    after = Config().learn_frames
    assert np.ptp(blended.heights_m[:after]) > 0 and np.ptp(blended.heights_m[after:]) == 0
    np.testing.assert_allclose(blended.bone_lengths_m,
                               0.75 * tracker.bone_lengths_m + 0.25 * prior, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(blended.heights_m, tracker.heights_m)  # H comes from the input alone
    # Given initial lengths are the prior instead of Contini's.
    given = np.full(8, 0.3)
    with_given = LimbLearner(PROFILE, Config(length_prior_weight=1.0), given).sequence(keraal_positions, confidence)
    np.testing.assert_array_equal(with_given.bone_lengths_m, np.broadcast_to(given, with_given.bone_lengths_m.shape))
    # The filter's model takes the blended lengths, exactly.
    traj = kinfilter.Filter("kinect_v2", config={"length_prior_weight": 0.25}).filter_sequence(keraal_positions)
    np.testing.assert_array_equal(traj.bone_lengths_m, blended.bone_lengths_m)


def test_symmetric_lengths_share_both_sides(keraal_positions):
    config = Config(symmetric_lengths=True)
    out = LimbLearner(PROFILE, config).sequence(keraal_positions, np.ones(keraal_positions.shape[:2]))
    own = LimbLearner(PROFILE, Config()).sequence(keraal_positions, np.ones(keraal_positions.shape[:2]))
    for left, right in (("forearm_left", "forearm_right"), ("thigh_left", "thigh_right")):
        a, b = BONES.index(left), BONES.index(right)
        np.testing.assert_array_equal(out.bone_lengths_m[:, a], out.bone_lengths_m[:, b])
        np.testing.assert_allclose(out.bone_lengths_m[:, a],
                                   0.5 * (own.bone_lengths_m[:, a] + own.bone_lengths_m[:, b]), rtol=1e-15)


def test_unobserved_bones_take_contini_lengths_of_the_height(keraal_positions):
    confidence = np.zeros(keraal_positions.shape[:2])
    f = kinfilter.Filter("kinect_v2", config={"height_m": 1.80})
    traj = f.filter_sequence(keraal_positions[:10], confidence[:10])
    np.testing.assert_allclose(traj.bone_lengths_m, np.tile(contini_lengths(1.80), (10, 1)), rtol=1e-15)
    assert traj.learning.height.source == "default"
    # Arms seen, legs never: the legs take Contini's lengths of the height the arms give.
    confidence[:, :12] = 1.0
    traj = f.filter_sequence(keraal_positions, confidence)
    height = traj.learning.height
    assert height.source == "segments"
    thigh = BONES.index("thigh_left")
    assert traj.bone_lengths_m[-1, thigh] == pytest.approx(contini_lengths(height.height_m)[thigh], rel=1e-12)
    assert not traj.learning.learned[:, thigh].any()


def test_given_lengths_are_the_initial_values_when_learning(keraal_positions):
    given = [0.30, 0.26, 0.31, 0.27, 0.45, 0.44, 0.46, 0.43]
    confidence = np.ones(keraal_positions.shape[:2])
    confidence[:5] = 0.0
    traj = kinfilter.Filter("kinect_v2", bone_lengths=given).filter_sequence(keraal_positions, confidence)
    np.testing.assert_array_equal(traj.bone_lengths_m[:5], np.tile(given, (5, 1)))
    assert traj.learning.learned[5:].all()
    assert not np.isclose(traj.bone_lengths_m[-1], given).any()


def test_keraal_arms_converge_within_3_s_and_stay_within_1_mm(keraal_positions):
    positions = keraal_positions
    traj = kinfilter.Filter("kinect_v2", config={"length_prior_weight": 0.0}).filter_sequence(positions)
    settled = int(3.0 * 30)
    arms = [("ShoulderLeft", "ElbowLeft", "upper_arm_left"), ("ElbowLeft", "WristLeft", "forearm_left"),
            ("ShoulderRight", "ElbowRight", "upper_arm_right"), ("ElbowRight", "WristRight", "forearm_right")]
    for a, b, bone in arms:
        curve = traj.bone_lengths_m[:, BONES.index(bone)]
        assert np.ptp(curve[settled:]) == 0.0, bone  # learning has settled and stays frozen
        raw = np.linalg.norm(positions[:, J[b]] - positions[:, J[a]], axis=1)
        out = np.linalg.norm(traj.positions_m[:, J[b]] - traj.positions_m[:, J[a]], axis=1)
        assert raw.std() > 0.01, bone  # the raw Kinect limb varies by centimetres ...
        assert out[settled:].std() <= 1e-3, bone  # ... the model's by under a millimetre
        assert 0.15 < curve[-1] < 0.40, bone
        assert curve[-1] == pytest.approx(raw[:60].mean(), rel=1e-12)  # N = 60 frames, all tracked


def _standing_skeleton(height_m: float, rotation: np.ndarray, floor_offset: np.ndarray):
    """A Kinect v2 skeleton standing upright with Contini's proportions: feet on the floor (y = 0
    before ``rotation`` and ``floor_offset``), head centroid at eye height 0.936 H."""
    r = _core.contini_ratios()
    h = height_m
    ankle_y = 0.04 * h
    knee_y = ankle_y + r["shank"] * h
    hip_y = knee_y + r["thigh"] * h
    shoulder_y = hip_y + 0.30 * h
    p = np.zeros((25, 3))
    for side, sign in (("Left", -1.0), ("Right", 1.0)):
        x_hip, x_shoulder = sign * r["hip_width"] * h / 2, sign * r["shoulder_width"] * h / 2
        p[J[f"Hip{side}"]] = x_hip, hip_y, 0.0
        p[J[f"Knee{side}"]] = x_hip, knee_y, 0.0
        p[J[f"Ankle{side}"]] = x_hip, ankle_y, 0.0
        p[J[f"Foot{side}"]] = x_hip, 0.0, 0.08
        p[J[f"Shoulder{side}"]] = x_shoulder, shoulder_y, 0.0
        p[J[f"Elbow{side}"]] = x_shoulder, shoulder_y - r["upper_arm"] * h, 0.0
        for joint in ("Wrist", "Hand", "HandTip", "Thumb"):
            p[J[f"{joint}{side}"]] = x_shoulder, shoulder_y - (r["upper_arm"] + r["forearm"]) * h, 0.0
    p[J["SpineBase"]] = 0.0, hip_y, 0.0
    p[J["SpineMid"]] = 0.0, (hip_y + shoulder_y) / 2, 0.0
    p[J["SpineShoulder"]] = 0.0, shoulder_y, 0.0
    p[J["Neck"]] = 0.0, shoulder_y + 0.03 * h, 0.0
    p[J["Head"]] = 0.0, r["eye_height"] * h, 0.0
    return p @ rotation.T + floor_offset


def _tilt() -> np.ndarray:
    a = np.radians(20.0)  # the camera looks down at 20 degrees
    return np.array([[1.0, 0.0, 0.0], [0.0, np.cos(a), -np.sin(a)], [0.0, np.sin(a), np.cos(a)]])


def test_height_from_a_given_floor_plane(keraal_positions):
    rotation, offset = _tilt(), np.array([0.1, -1.2, 2.8])
    frames = np.repeat(_standing_skeleton(1.62, rotation, offset)[None], 5, axis=0)
    normal = rotation @ np.array([0.0, 1.0, 0.0])
    plane = np.append(2.0 * normal, -2.0 * normal @ offset)  # not unit length: scale must not matter
    estimate = estimate_height(frames, floor_plane=plane)
    assert (estimate.source, estimate.frames) == ("floor_plane", 5)
    assert estimate.height_m == pytest.approx(1.62, abs=1e-12)
    # On KERAAL (seated), a floor 1.2 m below the camera: H is the head's mean height over it / 0.936.
    kinect_floor = (0.0, 1.0, 0.0, 1.2)
    f = kinfilter.Filter("kinect_v2", floor_plane=kinect_floor)
    traj = f.filter_sequence(keraal_positions)
    expected = (keraal_positions[:60, J["Head"], 1] + 1.2).mean() / 0.936
    assert traj.learning.height.source == "floor_plane"
    assert traj.learning.height.height_m == pytest.approx(expected, rel=1e-12)
    with pytest.raises(ValueError, match=r"floor_plane: expected 4 finite numbers"):
        kinfilter.Filter("kinect_v2", floor_plane=(0.0, 0.0, 0.0, 1.0))
    with pytest.raises(ValueError, match=r"floor_plane: only the learner's height estimate uses it"):
        kinfilter.Filter("kinect_v2", floor_plane=kinect_floor, learn=False)
    with pytest.raises(ValueError, match=r"learn: expected True or False, got 'yes'"):
        kinfilter.Filter("kinect_v2", learn="yes")


def test_height_from_an_estimated_floor():
    frames = np.repeat(_standing_skeleton(1.75, _tilt(), np.array([-0.2, -0.9, 3.1]))[None], 3, axis=0)
    estimate = estimate_height(frames)
    assert (estimate.source, estimate.frames) == ("estimated_floor", 3)
    assert estimate.height_m == pytest.approx(1.75, abs=1e-12)


def test_height_from_segments_when_the_performer_does_not_stand(keraal_positions):
    # A standing skeleton with its knees bent to 90 degrees (seated): no floor is estimated, and
    # the bones, all Contini's of 1.68 m, give H.
    frame = _standing_skeleton(1.68, np.eye(3), np.zeros(3))
    for side in ("Left", "Right"):
        knee, ankle = frame[J[f"Knee{side}"]].copy(), frame[J[f"Ankle{side}"]].copy()
        thigh = np.linalg.norm(frame[J[f"Hip{side}"]] - knee)
        frame[J[f"Knee{side}"]] = frame[J[f"Hip{side}"]] + (0.0, 0.0, thigh)
        frame[J[f"Ankle{side}"]] = frame[J[f"Knee{side}"]] - (0.0, np.linalg.norm(knee - ankle), 0.0)
    estimate = estimate_height(frame[None])
    assert estimate.source == "segments"
    assert estimate.height_m == pytest.approx(1.68, abs=1e-12)
    # KERAAL's performer is seated too.
    assert estimate_height(keraal_positions).source == "segments"


def test_azure_real_confidence_learns_from_tracked_joints_only(azure_recording):
    positions, confidence, timestamps = azure_recording
    profile = _core.profile("azure_kinect")
    f = kinfilter.Filter("azure_kinect")
    traj = f.filter_sequence(positions, confidence, timestamps)
    learning = traj.learning
    # A bone is measured only where both end joints are tracked (MEDIUM here), never at LOW/NONE.
    for b, (root, end) in enumerate(
        (limb.root, limb.middle) if k % 2 == 0 else (limb.middle, limb.end)
        for limb in profile.limbs for k in range(2)
    ):
        tracked = (confidence[:, root] >= 1.0) & (confidence[:, end] >= 1.0)
        np.testing.assert_array_equal(np.isfinite(learning.observed_lengths_m[:, b]), tracked)
    # The right shank is first measured at frame 50 (its ankle is LOW before): until then it has
    # Contini's length of the height estimated so far.
    shank = BONES.index("shank_right")
    first = int(np.argmax(learning.learned[:, shank]))
    assert first > 0 and not learning.learned[:first, shank].any()
    np.testing.assert_array_equal(traj.bone_lengths_m[:first, shank],
                                  bone_ratios()[shank] * learning.heights_m[:first])
    streamed = []
    for k in range(len(positions)):
        f.update(positions[k], confidence[k], timestamps[k])
        streamed.append([f.bone_lengths_m[b] for b in BONES])
    np.testing.assert_array_equal(np.array(streamed), traj.bone_lengths_m)


def test_after_flush_the_next_stream_is_a_new_filters(keraal_positions):
    # flush ends the stream: the core's clock and spline restart, and so must the learner
    # (its frame count, its averages), or the next stream's poses are not a new filter's.
    f = kinfilter.Filter("kinect_v2")
    for k, frame in enumerate(keraal_positions[:100]):
        f.update(frame, t_s=k / 30.0)
    f.flush()
    fresh = kinfilter.Filter("kinect_v2")
    for k, frame in enumerate(keraal_positions[100:]):
        pose, expected = f.update(frame, t_s=k / 30.0), fresh.update(frame, t_s=k / 30.0)
        assert (pose is None) == (expected is None)
        if pose is not None:
            np.testing.assert_array_equal(pose.positions_m, expected.positions_m)
        assert f.bone_lengths_m == fresh.bone_lengths_m
    assert f.height == fresh.height


def test_after_filter_sequence_the_filter_reports_the_lengths_it_ended_with(keraal_positions):
    f = kinfilter.Filter("kinect_v2", config={"learn_frames": 15})
    initial = f.bone_lengths_m
    traj = f.filter_sequence(keraal_positions)
    assert f.bone_lengths_m == dict(zip(BONES, traj.bone_lengths_m[-1]))
    assert f.bone_lengths_m != initial
    assert f.height == traj.learning.height
    # As after flush, the next frame begins a new stream.
    fresh = kinfilter.Filter("kinect_v2", config={"learn_frames": 15})
    f.update(keraal_positions[0])
    fresh.update(keraal_positions[0])
    assert f.bone_lengths_m == fresh.bone_lengths_m


def test_any_split_of_a_stream_into_blocks_learns_the_same(keraal_positions):
    # One implementation serves a frame and a recording: frames streamed, then blocks, give the
    # numbers of one pass, re-learning and the height estimate of the first N frames included.
    rng = np.random.default_rng(3)
    confidence = rng.choice([0.0, 1.0], p=[0.1, 0.9], size=keraal_positions.shape[:2])
    config = Config(learn_frames=20, relearn_distance_m=0.02, relearn_persist_frames=3)
    whole = LimbLearner(PROFILE, config).sequence(keraal_positions, confidence)
    assert any(frame >= 7 for frame, _ in whole.relearned)
    split = LimbLearner(PROFILE, config)
    streamed = stream(split, keraal_positions[:7], confidence[:7])
    blocks = [split.learn(keraal_positions[a:b], confidence[a:b]) for a, b in ((7, 30), (30, 31), (31, None))]
    np.testing.assert_array_equal(np.vstack([streamed] + [b.bone_lengths_m for b in blocks]), whole.bone_lengths_m)
    np.testing.assert_array_equal(np.concatenate([b.heights_m for b in blocks]), whole.heights_m[7:])
    assert sum((b.relearned for b in blocks), ()) == tuple(e for e in whole.relearned if e[0] >= 7)
    assert split.height == whole.height
