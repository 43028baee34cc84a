"""The learned performer file: ``kinfilter calibrate`` writes it from a real recording, C++
``load_performer`` (through the binding) reads the same lengths and config back, a C++ PoseFilter
made from it gives Python's poses, and bad files are errors naming the file and the key."""

import re
import sys

import numpy as np
import pytest

import kinfilter
from kinfilter import _core
from kinfilter.cli import main

from conftest import keraal_kinect_path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

CTK = keraal_kinect_path("CTK")
# Knobs off their defaults in each nested table and of each kind (number, enum, switch), and a
# learner's knob, so a field read into the wrong place shows.
CONFIG = kinfilter.Config(placement="paper", held_weight=0.5, collision_clearance_m=0.02, collision_arm_arm=False,
                          stand_in_mode="predict", trust_max_speed_m_s=7.5, smoother_span_s=0.3, learn_frames=40)


def _learned(config=None):
    recording = kinfilter.read(CTK)
    learned = kinfilter.Filter("kinect_v2", config)
    learned.filter_sequence(recording.positions_m, recording.confidence, recording.timestamps_s)
    return learned, recording


def test_calibrate_writes_what_the_filter_learned_and_cpp_reads_it(tmp_path, capsys):
    config_path, out = tmp_path / "my.toml", tmp_path / "performer.toml"
    CONFIG.save(config_path)
    assert main(["calibrate", str(CTK), "--out", str(out), "--config", str(config_path)]) == 0
    learned, _ = _learned(CONFIG)
    assert f"-> {out} (kinect_v2, height {learned.height.height_m:.3f} m from {learned.height.source})" in (
        capsys.readouterr().out)
    assert [p.name for p in tmp_path.iterdir()] == sorted(["my.toml", "performer.toml"])  # no temporary left
    performer = _core.load_performer(str(out))
    assert performer.profile == "kinect_v2"
    assert dict(zip(kinfilter.Filter.bone_names, performer.model.bone_lengths_m)) == learned.bone_lengths_m
    assert learned.bone_lengths_m != kinfilter.Filter("kinect_v2", learn=False).bone_lengths_m  # they were learned
    assert (performer.height_m, performer.height_source) == (learned.height.height_m, learned.height.source)
    assert repr(performer.config) == repr(CONFIG.core())


def _references(r) -> tuple:
    return tuple((tuple(c.offset_m), c.weight) for c in r.clavicles) + (
        (r.girdle.shoulders_from_pelvis_m, r.girdle.weight),)


def test_the_trunk_references_are_the_performers_saved_loaded_and_used(tmp_path):
    learned, recording = _learned()
    references = _references(learned.trunk_references)
    frozen = _core.FilterConfig().trust.clavicle_learn_frames
    assert min(c[1] for c in references[:2]) >= frozen and references[2][1] > 0  # learned in the recording
    path = kinfilter.save_performer(tmp_path / "p.toml", learned)
    performer = _core.load_performer(str(path))
    assert _references(performer.model.trunk_references) == references
    # A stream starts from them, and goes back to them on reset.
    loaded = kinfilter.load_performer(path)
    assert _references(loaded.trunk_references) == references
    fixed = kinfilter.Filter("kinect_v2", loaded.config, learned.bone_lengths_m, learn=False)
    assert _references(fixed.trunk_references)[0][1] == 0.0
    # Used: a filter that knows the trunk's references from the first frame judges the recording's
    # first second otherwise than one that learns them, and ends with the same (frozen) ones.
    first = slice(0, 30)
    with_references = loaded.filter_sequence(recording.positions_m[first], recording.confidence[first],
                                             recording.timestamps_s[first])
    learning = fixed.filter_sequence(recording.positions_m[first], recording.confidence[first],
                                     recording.timestamps_s[first])
    assert not np.array_equal(with_references.positions_m, learning.positions_m)
    assert _references(loaded.trunk_references) == references
    loaded.reset()
    assert _references(loaded.trunk_references) == references


def test_a_version_1_file_loads_without_trunk_references(tmp_path):
    learned, _ = _learned()
    text = kinfilter.save_performer(tmp_path / "p.toml", learned).read_text(encoding="utf-8")
    start, end = text.index("[trunk_references]"), text.index("[config]")
    old = tmp_path / "v1.toml"
    old.write_text(text[:start].replace(f"version = {_core.PERFORMER_FILE_VERSION}", "version = 1") + text[end:],
                   encoding="utf-8")
    performer = _core.load_performer(str(old))
    assert [c.weight for c in performer.model.trunk_references.clavicles] == [0.0, 0.0]
    assert performer.model.bone_lengths_m == _core.load_performer(str(tmp_path / "p.toml")).model.bone_lengths_m


def test_the_file_holds_the_config_in_config_tomls_layout(tmp_path):
    learned, _ = _learned(CONFIG)
    document = tomllib.loads(kinfilter.save_performer(tmp_path / "p.toml", learned).read_text(encoding="utf-8"))
    assert document["version"] == _core.PERFORMER_FILE_VERSION
    flat = {**document["learner"]}
    for key, value in document["config"].items():
        if isinstance(value, dict):
            flat.update({f"{key}_{name}": v for name, v in value.items()})
        else:
            flat[key] = value
    assert kinfilter.Config.from_mapping(flat) == CONFIG
    assert document["config"]["collision"] == tomllib.loads(CONFIG.to_toml())["collision"]
    with pytest.raises(ValueError, match="knobs: expected 'all', 'core' or 'learner', got 'c'"):
        CONFIG.to_toml(table="config", knobs="c")


def test_cpp_filter_from_the_performer_gives_pythons_poses(tmp_path):
    learned, recording = _learned(CONFIG)
    performer = _core.load_performer(str(kinfilter.save_performer(tmp_path / "p.toml", learned)))
    cpp = _core.PoseFilter(_core.profile(performer.profile), performer.model, performer.config)
    python = kinfilter.load_performer(tmp_path / "p.toml")
    compared = 0
    for positions, confidence, t_s in zip(recording.positions_m, recording.confidence, recording.timestamps_s):
        expected, got = python.update(positions, confidence, t_s), cpp.update(positions, confidence, t_s)
        assert (expected is None) == (not got)
        if expected is not None:
            np.testing.assert_allclose(got[0].positions_m, expected.positions_m, atol=1e-9, rtol=0)
            np.testing.assert_array_equal(got[0].flags, expected.flags)
            compared += 1
    assert compared == len(recording.timestamps_s) - 2  # the cubic spline's two frames of delay
    rest = python.flush()
    np.testing.assert_allclose(np.array([p.positions_m for p in cpp.flush()]), rest.positions_m, atol=1e-9, rtol=0)
    assert len(rest.timestamps_s) == 2


def _line_of(text: str, start: str) -> int:
    """The 1-based number of the line of ``text`` that starts with ``start``."""
    return next(k for k, line in enumerate(text.splitlines(), 1) if line.startswith(start))


@pytest.mark.parametrize("edit, message", [
    (lambda text: text.replace("thigh_left = ", "thigh_leftt = "),
     lambda text: f":{_line_of(text, 'thigh_leftt')}: unknown key bone_lengths_m.thigh_leftt"),
    (lambda text: text.replace(f"\nversion = {_core.PERFORMER_FILE_VERSION}\n", "\n"), lambda text: ": missing key version"),
    (lambda text: re.sub(r"clavicle_left_offset_m = \[[^,]*,", 'clavicle_left_offset_m = ["x",', text),
     lambda text: f":{_line_of(text, 'clavicle_left_offset_m')}: trunk_references.clavicle_left_offset_m: "
                  "expected [x, y, z] in metres"),
    (lambda text: re.sub(r"shoulders_from_pelvis_m = .*", "shoulders_from_pelvis_m = 3.0", text),
     lambda text: f":{_line_of(text, '[trunk_references]')}: trunk_references.girdle.shoulders_from_pelvis_m = 3, "
                  "expected a finite value in [0, 1]"),
    (lambda text: re.sub(r"clavicle_right_weight = .*\n", "", text),
     lambda text: ": missing key trunk_references.clavicle_right_weight"),
    (lambda text: text.replace("radius_scale = 1.0", "radius_scale = 99.0"),
     lambda text: f":{_line_of(text, 'radius_scale = 99')}: config.collision.radius_scale = 99, "
                  "expected a factor in [0.25, 2]"),
    (lambda text: "[config\n" + text, lambda text: ":1: not a performer file (not TOML"),
])
def test_bad_files_name_the_file_and_the_key(tmp_path, edit, message):
    path = tmp_path / "bad.toml"
    assert main(["calibrate", str(CTK), "--out", str(path)]) == 0
    text = edit(path.read_text(encoding="utf-8"))
    message = message(text)
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError) as error:
        _core.load_performer(str(path))
    assert str(error.value).startswith(str(path)) and f"{path}{message}" in str(error.value)


def test_save_performer_needs_a_filter_that_learned(tmp_path):
    with pytest.raises(ValueError, match="filter: expected a kinfilter.Filter that learns"):
        kinfilter.save_performer(tmp_path / "p.toml", kinfilter.Filter("kinect_v2", learn=False))
    assert not any(tmp_path.iterdir())


def test_calibrate_body_learns_the_named_body_of_a_file_of_several(tmp_path, capsys, azure_two_bodies):
    several = azure_two_bodies
    assert main(["calibrate", str(several), "--out", str(tmp_path / "p.toml")]) == 2
    assert "holds bodies [1, 2]; pass --body one of them" in capsys.readouterr().err
    lengths = {}
    for body in (1, 2):
        out = tmp_path / f"body{body}.toml"
        assert main(["calibrate", str(several), "--out", str(out), "--body", str(body)]) == 0
        recording = kinfilter.read(several, body_id=body)
        learned = kinfilter.Filter(recording.profile)
        learned.filter_sequence(recording.positions_m, recording.confidence, recording.timestamps_s)
        lengths[body] = _core.load_performer(str(out)).model.bone_lengths_m
        assert dict(zip(kinfilter.Filter.bone_names, lengths[body])) == learned.bone_lengths_m
    assert lengths[1] != lengths[2]  # two performers, each learned from its own body


def test_calibrate_errors_are_one_line_naming_the_file(tmp_path, capsys):
    missing = tmp_path / "none.txt"
    assert main(["calibrate", str(missing), "--out", str(tmp_path / "p.toml")]) == 2
    err = capsys.readouterr().err
    assert str(missing) in err and err.count("\n") == 1
    assert main(["calibrate", str(CTK), "--out", str(tmp_path / "p.toml"), "--profile", "azure_kinect"]) == 2
    assert capsys.readouterr().err == (f"kinfilter: error: {str(CTK)!r}: --profile azure_kinect: the file says its "
                                       "joints are kinect_v2's\n")
    assert not (tmp_path / "p.toml").exists()
