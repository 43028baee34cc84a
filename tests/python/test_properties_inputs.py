"""The properties of the public entries that take settings and files, over generated input (the
issue "Trustworthy under bad input"; test_properties_public has the streams): ``Config`` and the
filters' other arguments take a value or refuse it naming the argument, every output format reads
back to the poses written, a damaged file reads or is refused naming the file, and ``kinfilter
filter`` writes what ``Filter.filter_sequence`` gives. Derandomized, bounded, as there."""

import functools
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import kinfilter
from kinfilter.cli import main
from kinfilter.config import Config

from test_collision import STANDING
from test_properties import noisy_sequences
from test_properties_public import PERIOD_S, budget
from test_writers import READ_BACK_M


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
    np.testing.assert_allclose(back.positions_m, traj.positions_m, atol=READ_BACK_M, rtol=0)
    start = traj.timestamps_s[0] if name in ("bvh", "c3d") else 0.0  # these store a rate, not times
    np.testing.assert_allclose(back.timestamps_s, traj.timestamps_s - start, atol=1e-3)


@functools.lru_cache(maxsize=None)
def _written(name: str) -> bytes:
    """A file of four filtered standing frames in an output format."""
    traj = kinfilter.Filter("kinect_v2").filter_sequence(STANDING[None].repeat(4, 0))
    with tempfile.TemporaryDirectory() as folder:
        return kinfilter.write(Path(folder) / f"written.{name}", traj, "kinect_v2").read_bytes()


# Not C3D: kinfilter refuses a cut C3D file from its header before ezc3d reads it
# (test_bad_input), but ezc3d spends minutes on some files with two bytes overwritten (found by
# overwriting _written("c3d") two bytes at a time), which no check short of parsing the file as
# ezc3d does can foresee.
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
    assert back.positions_m.ndim == 3 and back.positions_m.shape[1:] == (len(back.joint_names), 3)
    assert back.confidence.shape == back.positions_m.shape[:2] == (len(back.timestamps_s), len(back.joint_names))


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
        want = kinfilter.Filter("kinect_v2").filter_sequence(recording.positions_m, recording.confidence,
                                                             recording.timestamps_s)
        np.testing.assert_allclose(kinfilter.read(out).positions_m, want.positions_m, atol=READ_BACK_M, rtol=0)
