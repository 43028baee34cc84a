"""The properties through every public entry, over generated input (the issue "Trustworthy under
bad input"): ``Filter.update`` and ``filter_sequence``, ``MultiFilter.update`` and
``filter_sequence``, the limb learner, ``Config``, the readers and writers and ``kinfilter
filter``. Good input gives valid poses (finite, the model's bone lengths, inside the limits, no
penetration) and streaming gives what batch gives; bad input is a ValueError or KeyError naming
the argument, and the filter goes on as if it had never seen it.

Hypothesis runs derandomized (a fixed seed: the same examples every run) within a bounded
budget of examples per test; the pose checks are test_properties' and test_collision's."""

import functools
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import kinfilter
from kinfilter import _core
from kinfilter.cli import main
from kinfilter.config import Config
from kinfilter.learner import LimbLearner

from test_collision import KINECT, STANDING, TOLERANCE_M, TRUNK, worst_learned_penetration_m
from test_multi import collect
from test_properties import check_pose_properties, noisy_sequences
from test_writers import READ_BACK_M

PERIOD_S = 1 / 30


def budget(examples: int):
    """Derandomized: the examples are fixed, so a failure reproduces and a pass stays a pass."""
    return settings(max_examples=examples, derandomize=True, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@st.composite
def limb_sequences(draw, frames=(1, 6)):
    """Frames around the standing pose with the trunk tracked and within 5 cm of it and the
    limbs thrown up to 35 cm about, with random tracking states (test_collision's setting,
    where the model can keep every segment apart); positions (T, 25, 3), confidence (T, 25)."""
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
    return (np.concatenate([np.array([p.positions for p in poses]).reshape(-1, 25, 3), tail.positions]),
            np.concatenate([np.array([p.flags for p in poses]).reshape(-1, 25), tail.flags]),
            np.concatenate([[p.t_s for p in poses], tail.timestamps]))


def assert_same_trajectory(got, want):
    np.testing.assert_array_equal(got.positions, want.positions)
    np.testing.assert_array_equal(got.joint_angles, want.joint_angles)
    np.testing.assert_array_equal(got.flags, want.flags)
    np.testing.assert_array_equal(got.timestamps, want.timestamps)


def assert_valid(inputs, traj, penetration=True):
    """test_properties' checks (finite, bone lengths, limits) and, for limb_sequences' frames,
    test_collision's (no two checked segments inside each other, each pose with its own frame's
    learned shapes)."""
    check_pose_properties("kinect_v2", inputs, traj, kinfilter.Filter("kinect_v2", learn=False)._core.model)
    if penetration:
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
    np.testing.assert_array_equal(streamed_positions, batch.positions)
    np.testing.assert_array_equal(streamed_flags, batch.flags)
    np.testing.assert_array_equal(streamed_t, batch.timestamps)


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
    "depth not a DepthFrame": (st.sampled_from([np.zeros((4, 4), np.uint16), "depth", 0]), "depth"),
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
                np.testing.assert_array_equal(a.positions, b.positions)
    assert_same_trajectory(f.flush(), fresh.flush())
    assert f.bone_lengths == fresh.bone_lengths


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
        np.testing.assert_array_equal(np.array([p.positions for p in poses]), traj.positions)
        np.testing.assert_array_equal(np.array([p.t_s for p in poses]), traj.timestamps)
        seen = np.array([p for bodies in frames for i, p, _ in bodies if i == body_id])
        # Without the penetration check: these examples find the case of
        # test_a_first_frame_with_a_knee_at_the_hip_learns_a_leg_the_model_cannot_keep_apart.
        assert_valid(seen, traj, penetration=False)


@pytest.mark.xfail(strict=True, reason="the learner takes a first frame's 8 cm thigh and 74 cm shank, and the "
                                       "self-collision stage finds no pose of that leg free of the trunk")
def test_a_first_frame_with_a_knee_at_the_hip_learns_a_leg_the_model_cannot_keep_apart():
    """Found by the MultiFilter examples above: every limb joint 3 cm off the standing pose, the
    left knee raised 35 cm, as a stream's first frame."""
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
            np.testing.assert_array_equal([p.positions for p in got[body_id]], [p.positions for p in want[body_id]])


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


# Configuration -------------------------------------------------------------------------------

_FIELDS = {f.name: f for f in Config.__dataclass_fields__.values()}
_ANY_VALUE = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**20, 10**20),
                       st.just(10**400), st.booleans(), st.text(max_size=8), st.none(),
                       st.lists(st.integers(), max_size=2), st.sampled_from(["paper", "fit", "cubic", "none"]))


@budget(600)
@given(st.sampled_from(sorted(_FIELDS)), _ANY_VALUE)
def test_a_config_value_is_taken_or_refused_naming_its_field(field, value):
    core_path = _FIELDS[field].metadata["core"]
    name = "config." + (".".join(core_path) if core_path else field)
    try:
        config = Config(**{field: value})
    except ValueError as error:
        assert str(error).startswith(f"{name} = ") or str(error).startswith(f"config.{field} = "), str(error)
        with pytest.raises(ValueError, match=r"^config\."):
            kinfilter.MultiFilter("kinect_v2", {field: value})
        return
    assert Config.from_toml(config.to_toml()) == config
    kinfilter.Filter("kinect_v2", config).filter_sequence(STANDING[None].repeat(3, 0))


@budget(300)
@given(st.sampled_from(["retire_after_s", "restart_distance_m", "bone_lengths", "floor_plane"]),
       st.one_of(_ANY_VALUE, st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=0, max_size=9),
                 st.dictionaries(st.sampled_from(kinfilter.Filter.bone_names + ("tail",)), st.floats(0.0, 2.0))))
def test_a_filters_other_arguments_are_taken_or_refused_by_name(argument, value):
    try:
        if argument in ("retire_after_s", "restart_distance_m"):
            kinfilter.MultiFilter("kinect_v2", **{argument: value})
        else:
            kinfilter.Filter("kinect_v2", **{argument: value}).filter_sequence(STANDING[None].repeat(3, 0))
    except (ValueError, KeyError) as error:
        message = str(error.args[0]) if error.args else ""
        assert message.startswith((argument, f"multi_config.{argument}")), message


# Files ---------------------------------------------------------------------------------------

@budget(100)
@given(noisy_sequences(), st.sampled_from(kinfilter.OUTPUT_FORMATS))
def test_every_output_format_reads_back_to_the_filtered_poses(sequence, name):
    positions, confidence = sequence
    traj = kinfilter.Filter("kinect_v2").filter_sequence(positions, confidence)
    with tempfile.TemporaryDirectory() as folder:
        if name in kinfilter.formats.FIXED_RATE_FORMATS and len(positions) == 1:
            with pytest.raises(ValueError, match="a trajectory of 1 frame has none"):
                kinfilter.write(Path(folder) / f"out.{name}", traj, "kinect_v2")
            return
        back = kinfilter.read(kinfilter.write(Path(folder) / f"out.{name}", traj, "kinect_v2"))
    assert back.profile == "kinect_v2"
    np.testing.assert_allclose(back.positions, traj.positions, atol=READ_BACK_M, rtol=0)
    start = traj.timestamps[0] if name in ("bvh", "c3d") else 0.0  # these store a rate, not times
    np.testing.assert_allclose(back.timestamps, traj.timestamps - start, atol=1e-3)


@functools.lru_cache(maxsize=None)
def _written(name: str) -> bytes:
    """A file of four filtered standing frames in an output format."""
    traj = kinfilter.Filter("kinect_v2").filter_sequence(STANDING[None].repeat(4, 0))
    with tempfile.TemporaryDirectory() as folder:
        return kinfilter.write(Path(folder) / f"written.{name}", traj, "kinect_v2").read_bytes()


# Not C3D: ezc3d, its reader, spends half a minute on some cut files (one cut at byte 982 of
# _written("c3d") took 28 s) before kinfilter's own check of the frames it read can refuse them.
DAMAGEABLE_FORMATS = tuple(name for name in kinfilter.OUTPUT_FORMATS if name != "c3d")


@budget(1000)
@given(st.sampled_from(DAMAGEABLE_FORMATS), st.data())
def test_a_damaged_file_reads_or_is_refused_naming_it(name, data):
    """Any cut or overwritten stretch of a written file: the reader of its format returns a
    recording of the profile's layout, or a ValueError naming the file, nothing else."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"damaged.{name}"
        content = bytearray(_written(name))
        start = data.draw(st.integers(0, len(content) - 1), label="start")
        if data.draw(st.booleans(), label="cut"):
            del content[start:]
        else:
            junk = data.draw(st.binary(min_size=1, max_size=16), label="junk")
            content[start:start + len(junk)] = junk
        path.write_bytes(bytes(content))
        reader = {"csv": "kinfilter_csv", "npz": "kinfilter_npz", "json": "kinfilter_json"}.get(name, name)
        try:
            back = kinfilter.read(path, format=reader)
        except ValueError as error:
            assert "damaged" in str(error), str(error)
            return
    assert back.positions.ndim == 3 and back.positions.shape[1:] == (len(back.joint_names), 3)
    assert back.confidence.shape == back.positions.shape[:2] == (len(back.timestamps), len(back.joint_names))


@budget(20)
@given(noisy_sequences().filter(lambda sequence: len(sequence[0]) > 1), st.sampled_from(kinfilter.OUTPUT_FORMATS))
def test_kinfilter_filter_writes_what_filter_sequence_gives(sequence, name):
    positions, confidence = sequence
    recorded = kinfilter.Trajectory(positions, np.zeros((len(positions), len(kinfilter.Filter.joint_angle_names))), np.zeros((len(positions), 25), np.uint16),
                                    np.arange(len(positions)) * PERIOD_S)
    with tempfile.TemporaryDirectory() as folder:
        source = kinfilter.write(Path(folder) / "in.csv", recorded, "kinect_v2")
        out = Path(folder) / f"out.{name}"
        assert main(["filter", str(source), "--out", str(out)]) == 0
        recording = kinfilter.read(source)
        want = kinfilter.Filter("kinect_v2").filter_sequence(recording.positions, recording.confidence,
                                                             recording.timestamps)
        np.testing.assert_allclose(kinfilter.read(out).positions, want.positions, atol=READ_BACK_M, rtol=0)
