"""One configuration for the whole filter: the learner's knobs (defaults here) and the C++ core's
(made from the core's FilterConfig field list, their one home). TOML in and out."""

from __future__ import annotations

import dataclasses
import math
import numbers
import sys
from pathlib import Path
from typing import Any, Mapping, Union

import numpy as np

from kinfilter import _core
from kinfilter.anthropometry import HEIGHT_RANGE_M

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

# Units shown beside a core knob, from its name's suffix (STYLE.md: units in the names); the
# first suffix that matches counts, so compound units come first.
_UNITS = {"_m_s": "m/s", "_rad_s": "rad/s", "_m": "m", "_hz": "Hz", "_rad": "rad", "_s": "s"}


def _knob(default, unit: str, doc: str, core: tuple = (), allowed: tuple = ()):
    """A field's default and metadata: ``core`` is the path of a C++ knob in _core.FilterConfig
    (("collision", "clearance_m") for ``config.collision.clearance_m``), empty for the learner's;
    ``allowed`` a learner's number's (low, high, what), which validate() checks and its doc ends
    with as the core's do (", WHAT in [low, high]")."""
    if allowed:
        low, high, what = allowed
        doc = f"{doc}, {what} in [{low}, {high}]"
    return dataclasses.field(default=default, metadata={"unit": unit, "doc": doc, "core": core, "allowed": allowed})


def _core_knobs(defaults, path: tuple = ()) -> list:
    """(name, type, field) of each knob of a bound C++ config (``defaults`` an instance of it),
    read from its field list; a nested config's knobs are named ``<struct>_<field>``."""
    knobs = []
    for name, doc in type(defaults).fields:
        value, where = getattr(defaults, name), path + (name,)
        if hasattr(type(value), "fields"):
            knobs += _core_knobs(value, where)
            continue
        if hasattr(type(value), "__members__"):  # an enum: Python and TOML take its name
            kind, value = "str", value.name
        else:
            kind = type(value).__name__
        unit = next((u for suffix, u in _UNITS.items() if name.endswith(suffix)), "")
        knobs.append(("_".join(where), kind, _knob(value, unit, doc, core=where)))
    return knobs


# The learner's own knobs (Algorithm 2, Sec. 4), checked here: the learner is Python's.
_LEARNER_KNOBS = [
    ("height_m", "float", _knob(
        1.70, "m", "standing height H for Contini's lengths while nothing is observed",
        allowed=(*HEIGHT_RANGE_M, "metres"))),
    ("learn_frames", "int", _knob(
        60, "frames", "N of Algorithm 2: observed frames averaged per bone before it freezes (Eq. (3))",
        allowed=(1, 100_000, "frames"))),
    ("relearn_distance_m", "float", _knob(
        0.10, "m", "MaxDist of Algorithm 2: a frozen bone departing by more than this is learned again, "
        "metres in (0, inf] (inf: never re-learn)")),
    ("relearn_persist_frames", "int", _knob(
        30, "frames", "consecutive observed frames a departure must last before the bone is re-learned",
        allowed=(1, 100_000, "frames"))),
    ("symmetric_lengths", "bool", _knob(
        False, "", "left and right bones share one length, the mean of both sides' learned lengths")),
    ("learn_confidence_threshold", "float", _knob(
        1.0, "", "confidence both end joints need for a frame to count in the learning",
        allowed=(0, 1, "a value"))),
    ("length_prior_weight", "float", _knob(
        0.5, "", "share of the prior (Contini's proportions of the estimated height H, or the given "
        "initial lengths) in each learned length, the rest Eq. (3)'s average of the tracker's, from "
        "the first frame on (with the height estimated so far); 0 is Algorithm 2 as published",
        allowed=(0, 1, "a value"))),
]


class _ConfigMethods:
    """The behaviour of :class:`Config`, whose fields are made from the core's field lists."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # numpy scalars become plain Python values
            _check_type(f.name, getattr(self, f.name), f.type)
            object.__setattr__(self, f.name, {"bool": bool, "int": int, "float": float, "str": str}[f.type](
                getattr(self, f.name)))
        self.validate()

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> "Config":
        """A config from a mapping; unknown keys are a ValueError naming them."""
        known = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(values) - set(known))
        if unknown:
            raise ValueError(f"config: unknown field(s) {unknown}, expected some of {sorted(known)}")
        return cls(**dict(values))

    @classmethod
    def from_toml(cls, text: str) -> "Config":
        """A config from TOML text: keys named as the fields, a nested C++ config's as a table
        (``[collision]`` with ``clearance_m``, or the flat ``collision_clearance_m``); missing
        ones default."""
        try:
            values = tomllib.loads(text)
        except tomllib.TOMLDecodeError as error:
            raise ValueError(f"config: not valid TOML: {error}") from None
        return cls.from_tables(values)

    @classmethod
    def from_tables(cls, values: Mapping[str, Any]) -> "Config":
        """A config from parsed TOML: a nested C++ config's knobs as a table (``{"collision":
        {"clearance_m": 0.01}}``) or flat (``collision_clearance_m``)."""
        flat = {}
        for key, value in values.items():
            if isinstance(value, dict):
                flat.update({f"{key}_{name}": v for name, v in value.items()})
            else:
                flat[key] = value
        return cls.from_mapping(flat)

    @classmethod
    def load(cls, path: Union[str, Path]) -> "Config":
        """A config from a TOML file."""
        return cls.from_toml(Path(path).read_text(encoding="utf-8"))

    def to_toml(self, table: str = "", knobs: str = "all") -> str:
        """TOML text of every field, each with its meaning and unit as a comment; a nested C++
        config's fields in its table, after the others. ``table`` writes them as that table (a
        nested config's as ``[table.collision]``), to sit in a larger file (a performer file);
        ``knobs`` is "all", "core" (the C++ core's alone) or "learner" (the learner's alone)."""
        if knobs not in ("all", "core", "learner"):
            raise ValueError(f"knobs: expected 'all', 'core' or 'learner', got {knobs!r}")
        prefix = (table,) if table else ()
        lines, current = [f"[{table}]" if table else "# kinfilter configuration"], ()
        fields = sorted(dataclasses.fields(self), key=lambda f: len(f.metadata["core"]) > 1)
        for f in fields:
            if knobs != "all" and bool(f.metadata["core"]) != (knobs == "core"):
                continue
            path = f.metadata["core"] or (f.name,)
            if path[:-1] != current:
                current = path[:-1]
                lines.append(f"\n[{'.'.join(prefix + current)}]")
            unit = f" [{f.metadata['unit']}]" if f.metadata["unit"] else ""
            lines.append(f"# {f.metadata['doc']}{unit}")
            lines.append(f"{path[-1]} = {_toml_value(getattr(self, f.name))}")
        return "\n".join(lines) + "\n"

    def save(self, path: Union[str, Path]) -> None:
        Path(path).write_text(self.to_toml(), encoding="utf-8")

    def __str__(self) -> str:
        width = max(len(f.name) for f in dataclasses.fields(self))
        rows = []
        for f in dataclasses.fields(self):
            value = f"{getattr(self, f.name)!r} {f.metadata['unit']}".strip()
            rows.append(f"{f.name:<{width}}  {value:<12}  {f.metadata['doc']}")
        return "\n".join(rows)

    def validate(self) -> None:
        """Raises ValueError naming the field, its value and what is allowed: the types and the
        learner's knobs here, the core's values by the core (``config.collision.clearance_m``)."""
        for f in dataclasses.fields(self):
            _check_type(f.name, getattr(self, f.name), f.type)
        for f in dataclasses.fields(self):
            if f.metadata["allowed"]:
                _check_range(f.name, getattr(self, f.name), *f.metadata["allowed"])
        if not self.relearn_distance_m > 0.0:  # inf is allowed: never re-learn
            raise ValueError(
                f"config.relearn_distance_m = {self.relearn_distance_m!r}, expected metres > 0 "
                "(inf never re-learns)"
            )
        self.core()

    def core(self) -> _core.FilterConfig:
        """The C++ core's part of this config (the core validates it)."""
        return _to_core(_CORE_PLAN, self)


def _core_plan(defaults, path: tuple = ()) -> tuple:
    """How Config.core() fills a bound C++ config (``defaults`` an instance of it), read once from
    its field list: its class, and per field its name with the knob it takes (or a nested
    config's plan) and an enum's options."""
    fields = []
    for name, _doc in type(defaults).fields:
        value, where = getattr(defaults, name), path + (name,)
        if hasattr(type(value), "fields"):
            fields.append((name, _core_plan(value, where), None))
        else:
            fields.append((name, "_".join(where), getattr(type(value), "__members__", None)))
    return type(defaults), fields


def _to_core(plan: tuple, config):
    """The bound C++ config a plan describes, holding ``config``'s knobs."""
    kind, fields = plan
    values = {}
    for name, source, options in fields:
        if isinstance(source, tuple):
            values[name] = _to_core(source, config)
            continue
        value = getattr(config, source)
        if options is not None:  # an enum's name, the form Python and TOML take
            if value not in options:
                raise ValueError(f"config.{source} = {value!r}, expected one of {sorted(options)}")
            value = options[value]
        values[name] = value
    return kind(**values)


_CORE_PLAN = _core_plan(_core.FilterConfig())
_CORE_KNOBS = _core_knobs(_core.FilterConfig())
# Field order: the core's top-level knobs, the learner's, then the nested C++ configs' (as
# to_toml writes them, tables last).
Config = dataclasses.make_dataclass(
    "Config",
    [k for k in _CORE_KNOBS if len(k[2].metadata["core"]) == 1]
    + _LEARNER_KNOBS
    + [k for k in _CORE_KNOBS if len(k[2].metadata["core"]) > 1],
    bases=(_ConfigMethods,),
    frozen=True,
)
Config.__module__ = __name__
Config.__doc__ = """Settings of a :class:`kinfilter.Filter`: the C++ core's knobs, made from
``_core.FilterConfig.fields`` (their defaults, docs and ranges live in C++,
``pose_filter.hpp``; a nested C++ config's knobs are ``<struct>_<field>``, e.g.
``collision_clearance_m``), and the learner's. Units are in the names, each field's meaning in
its metadata (``str(config)`` lists them all)."""


def _check_type(name: str, value: Any, kind: str) -> None:
    # Annotations are strings under `from __future__ import annotations`.
    number = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
    # A Python int has no bound, the core's numbers do: 10**400 would be an OverflowError below
    # or in the core, not a message naming the field.
    if number and kind == "float":
        try:
            float(value)
        except OverflowError:
            raise ValueError(f"config.{name} = {value!r}, expected a number within a double's range") from None
    if number and kind == "int" and isinstance(value, numbers.Integral) and not -2**31 <= value < 2**31:
        raise ValueError(f"config.{name} = {value!r}, expected an integer within 32 bits")
    # Only the field's own kind is judged: isnan of 10**400 given to a bool field overflows.
    ok = {
        "bool": lambda: isinstance(value, (bool, np.bool_)),
        "int": lambda: number and isinstance(value, numbers.Integral),
        "float": lambda: number and not math.isnan(value),
        "str": lambda: isinstance(value, str),
    }[kind]()
    if not ok:
        wanted = {"bool": "true or false", "int": "an integer", "float": "a number", "str": "a string"}[kind]
        raise ValueError(f"config.{name} = {value!r}, expected {wanted}, got {type(value).__name__}")


def _check_range(name: str, value, low, high, what: str) -> None:
    if not low <= value <= high:
        raise ValueError(f"config.{name} = {value!r}, expected {what} in [{low}, {high}]")


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)  # shortest text that reads back to the same float
    if isinstance(value, str):
        escaped = value.replace("\\", "\\\\").replace('"', '\\"')
        return f'"{escaped}"'
    raise TypeError(f"no TOML form for {type(value).__name__}")
