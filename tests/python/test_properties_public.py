"""The properties through every public entry, over generated input (the issue "Trustworthy under
bad input"), here the streams: ``Filter.update`` and ``filter_sequence``, ``MultiFilter.update``
and ``filter_sequence`` and the limb learner (test_properties_inputs has ``Config``, the other
arguments, the readers and writers and ``kinfilter filter``). Good input gives valid poses
(finite, the model's bone lengths, inside the limits, no penetration) and streaming gives what
batch gives; bad input is a ValueError or KeyError naming the argument, and the filter goes on
as if it had never seen it.

Hypothesis runs derandomized (a fixed seed: the same examples every run) within a bounded
budget of examples per test; the pose checks are test_properties' and test_collision's."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import kinfilter
from kinfilter import _core
from kinfilter.config import Config
from kinfilter.learner import LimbLearner

from test_collision import KINECT, STANDING, TOLERANCE_M, TRUNK, worst_learned_penetration_m
from test_multi import collect
from test_properties import check_pose_properties, noisy_sequences

PERIOD_S = 1 / 30


def budget(examples: int):
    """Derandomized: the examples are fixed, so a failure reproduces and a pass stays a pass."""
    return settings(max_examples=examples, derandomize=True, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@st.composite
def limb_sequences(draw, frames=(1, 6)):
    """Frames around the standing pose with the trunk tracked and within 5 cm of it and the
    limbs thrown up to 35 cm about, with random tracking states (test_collision's setting, where
    the model keeps every segment apart with fixed lengths); positions (T, 25, 3), confidence
    (T, 25)."""
    count = draw(st.integers(*frames))
    offsets = draw(arrays(np.float64, (count, 25, 3), elements=st.floats(-0.35, 0.35)))
    offsets[:, TRUNK] *= 0.05 / 0.35
    confidence = draw(arrays(np.float64, (count, 25), elements=st.sampled_from([0.0, 0.5, 1.0])))
    confidence[:, TRUNK] = 1.0
    return STANDING + offsets, confidence


def stream(f, positions, confidence):
    """Filter.update over the frames at 30 Hz, then flush: the poses as arrays."""
    poses = [f.update(p, c, k * PERIOD_S) for k, (p, c) in enumerate(zip(positions, confidence))]
    tail = f.flush()
    poses = [p for p in poses if p is not None]
    return (np.concatenate([np.array([p.positions_m for p in poses]).reshape(-1, 25, 3), tail.positions_m]),
            np.concatenate([np.array([p.flags for p in poses]).reshape(-1, 25), tail.flags]),
            np.concatenate([[p.t_s for p in poses], tail.timestamps_s]))


def assert_same_trajectory(got, want):
    np.testing.assert_array_equal(got.positions_m, want.positions_m)
    np.testing.assert_array_equal(got.joint_angles_rad, want.joint_angles_rad)
    np.testing.assert_array_equal(got.flags, want.flags)
    np.testing.assert_array_equal(got.timestamps_s, want.timestamps_s)


def assert_valid(inputs, traj):
    """test_properties' checks (finite, bone lengths, limits) and test_collision's (no two checked
    segments inside each other, each pose with its own frame's learned shapes)."""
    check_pose_properties("kinect_v2", inputs, traj, kinfilter.Filter("kinect_v2", learn=False)._core.model)
    assert worst_learned_penetration_m(KINECT, Config(), traj) <= TOLERANCE_M


# Filter --------------------------------------------------------------------------------------

@budget(200)
@given(limb_sequences(), st.sampled_from(["paper", "fit", "angles"]), st.sampled_from(["cubic", "linear", "none"]))
def test_streaming_update_gives_filter_sequences_valid_poses(sequence, placement, interpolation):
    positions, confidence = sequence
    config = {"placement": placement, "interpolation": interpolation}
    batch = kinfilter.Filter("kinect_v2", config).filter_sequence(positions, confidence,
                                                                  np.arange(len(positions)) * PERIOD_S)
    assert_valid(positions, batch)
    streamed_positions, streamed_flags, streamed_t = stream(kinfilter.Filter("kinect_v2", config), positions, confidence)
    np.testing.assert_array_equal(streamed_positions, batch.positions_m)
    np.testing.assert_array_equal(streamed_flags, batch.flags)
    np.testing.assert_array_equal(streamed_t, batch.timestamps_s)


# Each kind of bad argument to Filter.update, and the name its error must start with. A value
# drawn for it replaces the good frame's.
_BAD_UPDATES = {
    "positions of another shape": (st.tuples(st.integers(0, 30), st.integers(0, 4)).filter(lambda s: s != (25, 3)),
                                   "positions"),
    "positions not numbers": (st.sampled_from([np.full((25, 3), "x"), np.zeros((25, 3), complex), [[0.0] * 3] * 24 + [[0.0]]]),
                              "positions"),
    "a confidence outside [0, 1]": (st.tuples(st.integers(0, 24), st.one_of(
        st.floats(allow_nan=True, allow_infinity=True).filter(lambda v: not 0.0 <= v <= 1.0))), r"confidence\[\d+\]"),
    "confidence of another shape": (st.integers(0, 30).filter(lambda n: n != 25), "confidence"),
    "a time not after the last": (st.floats(-1e3, 0.0), "t_s"),
    "a time not a number": (st.sampled_from([np.nan, np.inf, -np.inf, True, "0.5", 10**400]), "t_s"),
    "depth not a DepthImage": (st.sampled_from([np.zeros((4, 4), np.uint16), "depth", 0]), "depth"),
}


def _spoiled(kind, value, positions, confidence, last_t_s):
    """The keyword arguments of the update after one at ``last_t_s`` with ``kind`` of bad
    argument ``value`` in place of a good one."""
    args = {"positions": positions, "confidence": confidence, "t_s": last_t_s + PERIOD_S, "depth": None}
    if kind == "positions of another shape":
        args["positions"] = np.zeros(value)
    elif kind == "positions not numbers":
        args["positions"] = value
    elif kind == "a confidence outside [0, 1]":
        args["confidence"] = confidence.copy()
        args["confidence"][value[0]] = value[1]
    elif kind == "confidence of another shape":
        args["confidence"] = np.ones(value)
    elif kind == "a time not after the last":
        args["t_s"] = last_t_s + value
    elif kind == "a time not a number":
        args["t_s"] = value
    else:
        args["depth"] = value
    return args


@st.composite
def bad_updates(draw):
    kind = draw(st.sampled_from(sorted(_BAD_UPDATES)))
    values, name = _BAD_UPDATES[kind]
    return kind, draw(values), name


@budget(300)
@given(noisy_sequences(), st.data(), bad_updates())
def test_a_rejected_update_names_its_argument_and_changes_nothing(sequence, data, bad):
    positions, confidence = sequence
    kind, value, name = bad
    at = data.draw(st.integers(1, len(positions)), label="rejected before frame")
    f, fresh = kinfilter.Filter("kinect_v2"), kinfilter.Filter("kinect_v2")
    for k in range(len(positions) + 1):
        if k == at:
            spoiled = _spoiled(kind, value, positions[k - 1], confidence[k - 1], (k - 1) * PERIOD_S)
            with pytest.raises((ValueError, KeyError), match=rf"^'?{name}"):
                f.update(**spoiled)
        if k < len(positions):  # as a filter that never saw the rejected call
            a, b = (g.update(positions[k], confidence[k], k * PERIOD_S) for g in (f, fresh))
            assert (a is None) == (b is None)
            if a is not None:
                np.testing.assert_array_equal(a.positions_m, b.positions_m)
    assert_same_trajectory(f.flush(), fresh.flush())
    assert f.bone_lengths_m == fresh.bone_lengths_m


@budget(100)
@given(noisy_sequences(), st.sampled_from(["millimetres", "timestamps", "confidence", "positions"]))
def test_a_rejected_sequence_names_its_argument_and_leaves_the_stream_alone(sequence, bad):
    positions, confidence = sequence
    f, fresh = kinfilter.Filter("kinect_v2"), kinfilter.Filter("kinect_v2")
    f.update(STANDING, None, 0.0)
    fresh.update(STANDING, None, 0.0)
    arguments = {"positions": positions, "confidence": confidence, "timestamps": None}
    name = {"millimetres": "frame 0: positions", "timestamps": "timestamps", "confidence": r"frame 0: confidence\[0\]",
            "positions": "positions"}[bad]
    if bad == "millimetres":
        arguments["positions"] = 1000.0 * np.repeat(STANDING[None], len(positions), axis=0)
    elif bad == "timestamps":
        arguments["timestamps"] = np.zeros(len(positions) + 1)
    elif bad == "confidence":
        arguments["confidence"] = np.full_like(confidence, 2.0)
    else:
        arguments["positions"] = positions[..., :2]
    with pytest.raises(ValueError, match=rf"^{name}"):
        f.filter_sequence(**arguments)
    assert_same_trajectory(f.flush(), fresh.flush())


# MultiFilter ---------------------------------------------------------------------------------

@st.composite
def crowds(draw):
    """Up to three bodies (ids 0-9, 1.5 m apart) over up to eight frames, each body seen in a
    random subset of them: ``(frames, timestamps)`` as MultiFilter.filter_sequence takes them."""
    ids = draw(st.lists(st.integers(0, 9), min_size=1, max_size=3, unique=True))
    count = draw(st.integers(1, 8))
    frames = []
    for k in range(count):
        bodies = []
        for slot, body_id in enumerate(ids):
            if draw(st.booleans()) or k == 0:
                positions, confidence = draw(limb_sequences(frames=(1, 1)))
                bodies.append((body_id, positions[0] + [1.5 * slot, 0.0, 0.0],
                               draw(st.sampled_from([None, confidence[0]]))))
        frames.append(draw(st.permutations(bodies)))
    return frames, draw(st.sampled_from([PERIOD_S, 0.5])) * np.arange(count)


@budget(150)
@given(crowds())
def test_multi_filter_streaming_gives_filter_sequences_valid_poses(crowd):
    frames, timestamps = crowd
    batch = kinfilter.MultiFilter("kinect_v2", retire_after_s=1.0).filter_sequence(frames, timestamps)
    multi = kinfilter.MultiFilter("kinect_v2", retire_after_s=1.0)
    streamed = {}
    for bodies, t in zip(frames, timestamps):
        collect(streamed, multi.update(bodies, t))
    collect(streamed, multi.flush())
    assert sorted(streamed) == sorted(batch)
    for body_id, traj in batch.items():
        poses = streamed[body_id]
        np.testing.assert_array_equal(np.array([p.positions_m for p in poses]), traj.positions_m)
        np.testing.assert_array_equal(np.array([p.t_s for p in poses]), traj.timestamps_s)
        seen = np.array([p for bodies in frames for i, p, _ in bodies if i == body_id])
        assert_valid(seen, traj)


def test_a_first_frame_with_a_knee_at_the_hip_keeps_the_leg_apart_from_the_trunk():
    """Found by the MultiFilter examples above: every limb joint 3 cm off the standing pose, the
    left knee raised 35 cm, as a stream's first frame. Eq. (3) alone learns an 8 cm thigh and a
    74 cm shank from it, and the self-collision stage finds no pose of that leg free of the
    trunk; the prior's share from the first frame on (length_prior_weight) keeps the thigh long
    enough."""
    frame = STANDING.copy()
    frame[[j for j in range(25) if j not in TRUNK]] += 0.03
    frame[KINECT.joint_index("KneeLeft"), 1] += 0.32
    assert_valid(frame[None], kinfilter.Filter("kinect_v2").filter_sequence(frame[None]))


# Bad bodies (ids 10 and up: a crowd's are below) and what their error says after "bodies[i]".
_BAD_BODIES = {
    "an id twice": ((None, STANDING, None), r": body id \d+ appears twice"),
    "positions of another shape": ((10, np.zeros((24, 3)), None), r"\.positions: expected shape"),
    "a confidence below 0": ((11, STANDING, np.full(25, -0.5)), r"\.confidence\[0\]"),
    "a first frame in millimetres": ((12, 1000.0 * STANDING, None), r"\.positions: the first frame's limb bones"),
    "a negative id": ((-3, STANDING, None), r": expected a body id"),
    "no confidence slot": ((13, STANDING), r": expected a tuple"),
}


@budget(150)
@given(crowds(), st.data())
def test_a_rejected_multi_frame_names_the_body_and_changes_nothing(crowd, data):
    frames, timestamps = crowd
    at = data.draw(st.integers(0, len(frames) - 1), label="rejected before frame")
    multi, fresh = kinfilter.MultiFilter("kinect_v2"), kinfilter.MultiFilter("kinect_v2")
    for k in range(at):
        multi.update(frames[k], timestamps[k])
        fresh.update(frames[k], timestamps[k])
    bodies = list(frames[at])
    kinds = sorted(_BAD_BODIES) if bodies else sorted(set(_BAD_BODIES) - {"an id twice"})
    kind = data.draw(st.sampled_from(kinds), label="bad body")
    # A repeated id is the second of the two.
    slot = data.draw(st.integers(1 if kind == "an id twice" else 0, len(bodies)), label="slot")
    bad, message = _BAD_BODIES[kind]
    bodies.insert(slot, (bodies[0][0],) + bad[1:] if kind == "an id twice" else bad)
    name = rf"bodies\[{slot}\]{message}"
    with pytest.raises(ValueError, match=rf"^{name}"):
        multi.update(bodies, timestamps[at])
    assert multi.ids == fresh.ids
    for k in range(at, len(frames)):
        got, want = {}, {}
        collect(got, multi.update(frames[k], timestamps[k]))
        collect(want, fresh.update(frames[k], timestamps[k]))
        assert sorted(got) == sorted(want)
        for body_id in want:
            np.testing.assert_array_equal([p.positions_m for p in got[body_id]], [p.positions_m for p in want[body_id]])


# The limb learner ----------------------------------------------------------------------------

@budget(200)
@given(noisy_sequences(), st.integers(1, 4), st.integers(1, 3), st.sampled_from([0.01, 0.1]), st.booleans(),
       st.sampled_from([0.0, 0.3]), st.data())
def test_the_learner_streams_as_it_learns_a_block_and_keeps_lengths_a_model_takes(
        sequence, learn_frames, persist_frames, distance_m, symmetric, prior_weight, data):
    positions, confidence = sequence
    config = Config(learn_frames=learn_frames, relearn_persist_frames=persist_frames, relearn_distance_m=distance_m,
                    symmetric_lengths=symmetric, length_prior_weight=prior_weight)
    learner = LimbLearner(KINECT, config)
    batch = learner.sequence(positions, confidence)
    streamed = np.array([learner.update(p, c) for p, c in zip(positions, confidence)])
    np.testing.assert_array_equal(streamed, batch.bone_lengths_m)
    split = data.draw(st.integers(0, len(positions)), label="split")
    blocks = learner.fresh()
    first, second = blocks.learn(positions[:split], confidence[:split]), blocks.learn(positions[split:], confidence[split:])
    np.testing.assert_array_equal(np.concatenate([first.bone_lengths_m, second.bone_lengths_m]), batch.bone_lengths_m)
    assert learner.relearned == batch.relearned
    low, high = _core.BodyModel.min_bone_length_m, _core.BodyModel.max_bone_length_m
    assert ((batch.bone_lengths_m >= low) & (batch.bone_lengths_m <= high)).all()
