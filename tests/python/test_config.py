"""The one configuration: defaults, validation naming the field, TOML in and out, printing."""

import dataclasses
import math
import re

import pytest

import kinfilter
from kinfilter import _core
from kinfilter.config import Config


def test_core_defaults_come_from_the_core():
    core, config = _core.FilterConfig(), Config()
    fields = ("confidence_threshold", "output_rate_hz", "default_rate_hz", "fit_iterations", "held_weight")
    for name in fields:
        assert getattr(config, name) == getattr(core, name), name
    assert config.placement == core.placement.name and config.interpolation == core.interpolation.name
    assert repr(config.core()) == repr(core)


def test_every_core_field_is_a_config_field_and_back():
    # Config is made from the core's field lists: each C++ field, nested ones included, is a
    # knob named by its path, with the C++ default, and Config.core() sets it.
    def leaves(defaults, path=()):
        for name, _doc in type(defaults).fields:
            value = getattr(defaults, name)
            if hasattr(type(value), "fields"):
                yield from leaves(value, path + (name,))
            else:
                yield path + (name,), value

    cpp = dict(leaves(_core.FilterConfig()))
    python = {f.metadata["core"]: f.name for f in dataclasses.fields(Config) if f.metadata["core"]}
    assert set(cpp) == set(python)
    config = Config()
    for path, value in cpp.items():
        assert python[path] == "_".join(path)
        assert getattr(config, python[path]) == getattr(value, "name", value), path
    changed = Config(collision_clearance_m=0.05, fit_iterations=3).core()
    assert (changed.collision.clearance_m, changed.fit_iterations) == (0.05, 3)


def test_toml_takes_nested_tables_and_flat_keys():
    nested = Config.from_toml("[collision]\nclearance_m = 0.02\narm_arm = false\n")
    assert nested == Config(collision_clearance_m=0.02, collision_arm_arm=False)
    assert Config.from_toml("collision_clearance_m = 0.02\ncollision_arm_arm = false\n") == nested
    assert "[collision]\n" in nested.to_toml()


def test_core_maps_the_fields_to_the_cpp_struct():
    config = Config(confidence_threshold=0.3, placement="paper", interpolation="linear",
                    output_rate_hz=60.0, default_rate_hz=15.0, fit_iterations=4, held_weight=0.5)
    core = config.core()
    assert (core.confidence_threshold, core.output_rate_hz, core.default_rate_hz) == (0.3, 60.0, 15.0)
    assert (core.fit_iterations, core.held_weight) == (4, 0.5)
    assert core.placement == _core.Placement.paper and core.interpolation == _core.Interpolation.linear


@pytest.mark.parametrize(
    "config",
    [
        Config(),
        Config(learn_frames=90, relearn_distance_m=math.inf, relearn_persist_frames=1,
               symmetric_lengths=True, learn_confidence_threshold=0.5, height_m=1.62,
               placement="paper", interpolation="none", output_rate_hz=120.0, held_weight=1.0),
    ],
)
def test_toml_round_trips(tmp_path, config):
    assert Config.from_toml(config.to_toml()) == config
    path = tmp_path / "filter.toml"
    config.save(path)
    assert Config.load(path) == config


def test_toml_may_give_only_some_fields():
    config = Config.from_toml("learn_frames = 30\nsymmetric_lengths = true\n")
    assert config == dataclasses.replace(Config(), learn_frames=30, symmetric_lengths=True)


@pytest.mark.parametrize(
    "fields, pattern",
    [
        ({"learn_frames": 0}, r"config.learn_frames = 0, expected frames in \[1, 100000\]"),
        ({"learn_frames": 2.5}, r"config.learn_frames = 2.5, expected an integer, got float"),
        ({"relearn_distance_m": 0.0}, r"config.relearn_distance_m = 0.0, expected metres > 0"),
        ({"relearn_distance_m": -0.1}, r"config.relearn_distance_m = -0.1, expected metres > 0"),
        ({"relearn_distance_m": math.nan}, r"config.relearn_distance_m = nan, expected a number"),
        ({"relearn_persist_frames": 0}, r"config.relearn_persist_frames = 0, expected frames"),
        ({"symmetric_lengths": "yes"}, r"config.symmetric_lengths = 'yes', expected true or false, got str"),
        ({"symmetric_lengths": 1}, r"config.symmetric_lengths = 1, expected true or false, got int"),
        ({"learn_confidence_threshold": 1.5},
         r"config.learn_confidence_threshold = 1.5, expected a value in \[0"),
        ({"height_m": 3.0}, r"config.height_m = 3.0, expected metres in \[0.5, 2.8\]"),
        ({"fit_iterations": True}, r"config.fit_iterations = True, expected an integer, got bool"),
        ({"interpolation": "quintic"}, r"config.interpolation = 'quintic', expected one of"),
        ({"default_rate_hz": 0.0}, r"config.default_rate_hz = 0"),
        ({"smoothing": 0.5}, r"config: unknown field\(s\) \['smoothing'\]"),
    ],
)
def test_bad_configs_name_the_field(fields, pattern):
    with pytest.raises(ValueError, match=pattern):
        Config.from_mapping(fields)
    with pytest.raises(ValueError, match=pattern):
        kinfilter.Filter("kinect_v2", config=fields)


def test_bad_toml_is_a_value_error():
    with pytest.raises(ValueError, match="config: not valid TOML"):
        Config.from_toml("learn_frames = = 3")
    with pytest.raises(ValueError, match=r"config.learn_frames = 'many', expected an integer"):
        Config.from_toml('learn_frames = "many"')


def test_printing_lists_every_knob_with_its_unit():
    text = str(Config())
    lines = text.splitlines()
    assert len(lines) == len(dataclasses.fields(Config))
    for f in dataclasses.fields(Config):
        line = next(line for line in lines if line.startswith(f.name + " "))
        assert f.metadata["unit"] in line and f.metadata["doc"] in line
    assert "relearn_distance_m" in text and "0.1 m" in text and "60 frames" in text


def test_a_filter_takes_a_config_from_toml(tmp_path, keraal_positions):
    path = tmp_path / "filter.toml"
    Config(learn_frames=10, interpolation="none").save(path)
    f = kinfilter.Filter("kinect_v2", config=Config.load(path))
    traj = f.filter_sequence(keraal_positions)
    # Learned over 10 frames, and from frame 10 on blended with the prior once (length_prior_weight).
    assert (traj.bone_lengths_m[10:] == traj.bone_lengths_m[10]).all()
    default = kinfilter.Filter("kinect_v2").filter_sequence(keraal_positions)
    assert not (default.bone_lengths_m[10:] == default.bone_lengths_m[10]).all()


def test_cli_prints_the_config_and_its_toml_loads_back(tmp_path, capsys):
    from kinfilter.cli import main

    assert main(["config", "--toml"]) == 0
    text = capsys.readouterr().out
    assert Config.from_toml(text) == Config()
    path = tmp_path / "filter.toml"
    path.write_text(text.replace("learn_frames = 60", "learn_frames = 45"))
    assert main(["config", str(path)]) == 0
    assert re.search(r"^learn_frames +45 frames ", capsys.readouterr().out, re.M)


def test_numpy_scalars_become_python_values():
    import numpy as np

    config = Config(learn_frames=np.int64(30), height_m=np.float32(1.5), symmetric_lengths=np.bool_(True))
    assert type(config.learn_frames) is int and type(config.height_m) is float
    assert config.symmetric_lengths is True
    assert Config.from_toml(config.to_toml()) == config
