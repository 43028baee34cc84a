"""A learned performer for the C++ core: what a Filter learned from a recording (the bone lengths,
the height) with its config, in one TOML file that C++ ``kinfilter::load_performer``
(performer.hpp, which describes the layout) reads, so a PoseFilter on a robot runs with the
performer's model and learns nothing there."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Optional, Union

from kinfilter import _core
from kinfilter.config import Config, _toml_value, tomllib
from kinfilter.filter import Filter
from kinfilter.formats import read
from kinfilter.formats.recording import temporary_path


def save_performer(path: Union[str, Path], filter: Filter) -> Path:
    """Writes what ``filter`` (one that learns) ended with: its profile, bone lengths, height
    estimate and trunk references, and its config (the core's knobs under ``[config]``, the learner's under
    ``[learner]`` as a record of how the lengths were learned). Written under a temporary name in
    the same folder, then renamed: the path holds a whole file or none."""
    if not isinstance(filter, Filter) or not filter.learn:
        raise ValueError("filter: expected a kinfilter.Filter that learns (learn=True), "
                         "after filter_sequence or a stream of frames")
    path = Path(path)
    height = filter.height
    lines = [
        "# kinfilter performer: what the filter learned, for C++ kinfilter::load_performer",
        f"version = {_core.PERFORMER_FILE_VERSION}",
        f"profile = {_toml_value(filter.profile.name)}",
        f"# standing height estimate [m], from {height.frames} frame(s)",
        f"height_m = {_toml_value(height.height_m)}",
        f"height_source = {_toml_value(height.source)}",
        "",
        "# the learned bone lengths [m]",
        "[bone_lengths_m]",
        *(f"{name} = {_toml_value(float(length))}" for name, length in filter.bone_lengths_m.items()),
        "",
        *_trunk_lines(filter.trunk_references),
        filter.config.to_toml(table="config", knobs="core"),
        "# the learner's settings that made these lengths (C++ does not learn, and ignores them)",
        filter.config.to_toml(table="learner", knobs="learner"),
    ]
    temporary = temporary_path(path)
    try:
        temporary.write_text("\n".join(lines), encoding="utf-8")
        os.replace(temporary, path)
    finally:
        if temporary.exists():
            temporary.unlink()
    return path


def _trunk_lines(references) -> list:
    """The ``[trunk_references]`` table (performer.hpp has its layout)."""
    lines = ["# the trunk's learned references: each shoulder's place from the neck in the trunk frame [m]",
             "# (the hips' right, the trunk's up, forward) and the shoulders' distance from the pelvis [m],",
             "# each with the weight of the frames that made it",
             "[trunk_references]"]
    for side, clavicle in zip(("left", "right"), references.clavicles):
        lines.append(f"clavicle_{side}_offset_m = [{', '.join(_toml_value(float(v)) for v in clavicle.offset_m)}]")
        lines.append(f"clavicle_{side}_weight = {_toml_value(float(clavicle.weight))}")
    lines.append(f"shoulders_from_pelvis_m = {_toml_value(float(references.girdle.shoulders_from_pelvis_m))}")
    lines.append(f"shoulders_from_pelvis_weight = {_toml_value(float(references.girdle.weight))}")
    return lines + [""]


def load_performer(path: Union[str, Path]) -> Filter:
    """A filter that runs as C++ does with the performer file at ``path``: its profile, bone
    lengths, trunk references and config, learning nothing (``learn=False``). The file is read by
    the C++ reader, whose ValueError names the file, the key and its line."""
    performer = _core.load_performer(str(path))
    document = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    # The learner's knobs, a record in the file, make the config whole; the core's are [config].
    config = Config.from_tables({**document.get("learner", {}), **document["config"]})
    return Filter(performer.profile, config, list(performer.model.bone_lengths_m), learn=False,
                  trunk_references=performer.model.trunk_references)


def calibrate(recording: Union[str, Path], out: Union[str, Path], profile: Optional[str] = None,
              config: Optional[Config] = None, *, body_id: Optional[int] = None) -> Filter:
    """Filters ``recording`` with learning and saves the performer it learned at ``out``; the
    filter, which holds what it learned. ``body_id``: the body of an Azure Kinect file that holds
    several."""
    data = read(recording, body_id=body_id)
    try:
        profile = data.profile_for(profile)
    except ValueError as error:  # its message is about the joints; say whose
        raise ValueError(f"{str(recording)!r}: {error}") from None
    learned = Filter(profile, config)
    learned.filter_sequence(data.positions_m, data.confidence, data.timestamps_s)
    save_performer(out, learned)
    return learned
