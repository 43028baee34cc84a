"""The one type every reader returns, and the checks every reader shares."""

from __future__ import annotations

import dataclasses
import json
import os
import warnings
from pathlib import Path
from typing import Iterable, List, Optional, Sequence, Tuple

import numpy as np

from kinfilter import _core
from kinfilter._renamed import renamed
from kinfilter.filter import time_span


@dataclasses.dataclass(frozen=True, repr=False)
class Recording:
    """One recorded sequence.

    positions_m: (T, J, 3) metres; NaN where a joint is missing.
    confidence: (T, J) in [0, 1] (1 where the format stores none).
    timestamps_s: (T,) seconds, increasing.
    profile: the kinfilter skeleton profile of the layout, or None for data no tracker made
        (motion-capture skeletons and rigid-body targets no mapping fits).
    joint_names: (J,) names, in the order of the second axis.
    orientations: (T, J, 4) unit quaternions (x, y, z, w) of each joint or target in the file's
        frame, where the format has them, else None.
    note: what the reader assumed that the file does not say (a unit it inferred, a mapping it
        applied), one sentence each; empty when it assumed nothing.
    """

    positions_m: np.ndarray
    confidence: np.ndarray
    timestamps_s: np.ndarray
    profile: Optional[str]
    joint_names: Tuple[str, ...]
    orientations: Optional[np.ndarray] = None
    note: str = ""

    positions = renamed("positions", "positions_m")
    timestamps = renamed("timestamps", "timestamps_s")

    def __repr__(self) -> str:  # a summary: the arrays' numbers would fill the screen
        return (f"Recording({self.profile or 'no profile'}, {len(self.timestamps_s)} frames x "
                f"{len(self.joint_names)} joints, {time_span(self.timestamps_s)})")

    def joint(self, name: str) -> np.ndarray:
        """(T, 3) positions of one joint by name; KeyError naming the known joints."""
        if name not in self.joint_names:
            raise KeyError(f"joint {name!r} is not in this recording; known: {list(self.joint_names)}")
        return self.positions_m[:, self.joint_names.index(name)]

    def profile_for(self, given: Optional[str]) -> str:
        """The profile to filter with: the file's, or ``given`` (``--profile``) when the file does
        not say; ValueError when they disagree or neither says."""
        if given is not None:
            check_profile_name(given, "profile=")
        if given is not None and self.profile is not None and given != self.profile:
            raise ValueError(f"profile= {given}: the file says its joints are {self.profile}'s")
        profile = self.profile or given
        if profile is None:
            raise ValueError(f"its {len(self.joint_names)} joints ({', '.join(self.joint_names[:4])}, ...) "
                             f"fit no profile or named mapping; pass profile= if they are one of "
                             f"{list(_core.profile_names())}")
        return profile


def check_profile_name(name: str, argument: str = "profile") -> None:
    """ValueError naming ``argument`` unless ``name`` is a shipped skeleton profile."""
    if name not in _core.profile_names():
        raise ValueError(f"{argument}: expected one of {list(_core.profile_names())}, got {name!r}")


def file_error(path: Path, message: str, line: Optional[int] = None, frame: Optional[int] = None) -> ValueError:
    """A ValueError that names the file and, where one applies, the line (1-based, as editors
    count) or the frame (0-based, as arrays count): ``'x.txt': line 3: ...``."""
    where = "" if line is None else f"line {line}: "
    where += "" if frame is None else f"frame {frame}: "
    return ValueError(f"{str(path)!r}: {where}{message}")


def text_lines(path: Path) -> List[str]:
    """The file's lines; ValueError naming the file and line where it is not UTF-8 text."""
    data = Path(path).read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data[:error.start].count(b"\n") + 1
        raise file_error(path, "expected UTF-8 text, got binary data", line=line) from None
    if "\0" in text:
        raise file_error(path, "expected text, got binary data (NUL bytes)", line=text[:text.index("\0")].count("\n") + 1)
    return text.splitlines()


def numeric_rows(path: Path, rows: Sequence[Sequence[str]], line_numbers: Iterable[int], columns: int,
                 what: str) -> np.ndarray:
    """(N, columns) float64 from rows of number strings; ValueError naming the first line with
    the wrong count or a field that is not a number (NaN spelled out is a number: a missing value)."""
    line_numbers = list(line_numbers)
    for row, line in zip(rows, line_numbers):
        if len(row) != columns:
            raise file_error(path, f"a {what} row has {columns} numbers, got {len(row)} (truncated or not {what}?)",
                             line=line)
    try:
        return np.array(rows, dtype=np.float64).reshape(len(rows), columns)
    except ValueError:
        for row, line in zip(rows, line_numbers):
            for field in row:
                try:
                    float(field)
                except ValueError:
                    raise file_error(path, f"expected a number, got {field!r}", line=line) from None
        raise


def rows_of_numbers(path: Path, columns: int, what: str, delimiter: Optional[str] = None,
                    header_lines: int = 0) -> np.ndarray:
    """A numeric table of ``columns`` columns (whitespace-separated, or by ``delimiter``) after
    ``header_lines`` lines; ValueError naming the file and line where it is not one."""
    try:  # numpy's C parser first: a one-hour recording takes it a second or two
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # an empty table warns in numpy: it fails here instead
            rows = np.loadtxt(path, ndmin=2, dtype=np.float64, delimiter=delimiter, skiprows=header_lines,
                              comments=None, encoding="utf-8")
        if rows.shape[1] == columns and len(rows) > 0:
            return rows
    except (ValueError, UserWarning):
        pass
    # Line by line, to name the line that is wrong.
    lines = text_lines(path)
    kept = [(i + 1, line.split(delimiter)) for i, line in enumerate(lines) if i >= header_lines and line.strip()]
    if not kept:
        raise file_error(path, f"expected {what} rows of {columns} numbers, got no data")
    return numeric_rows(path, [r for _, r in kept], [n for n, _ in kept], columns, what)


def constant_interval_s(timestamps: np.ndarray, what: str) -> float:
    """The one frame interval a fixed-rate format stores; ValueError when the trajectory's
    timestamps stray from it by more than a quarter of a frame (give an output rate)."""
    if len(timestamps) < 2:
        raise ValueError(f"{what} stores a frame rate, and a trajectory of {len(timestamps)} frame has none")
    interval = float(np.median(np.diff(timestamps)))
    expected = timestamps[0] + interval * np.arange(len(timestamps))
    worst = int(np.argmax(np.abs(timestamps - expected)))
    if abs(timestamps[worst] - expected[worst]) > 0.25 * interval:
        raise ValueError(f"{what} stores a constant frame rate, and frame {worst} is "
                         f"{timestamps[worst] - expected[worst]:+.4f} s off it; filter with an output rate "
                         f"(Config.output_rate_hz)")
    return interval


def load_json(path: Path) -> dict:
    try:
        with open(path, encoding="utf-8") as stream:
            document = json.load(stream)
    except UnicodeDecodeError:
        raise file_error(path, "expected UTF-8 JSON text, got binary data") from None
    except json.JSONDecodeError as error:
        raise file_error(path, f"not valid JSON ({error.msg})", line=error.lineno) from None
    if not isinstance(document, dict):
        raise file_error(path, "expected a JSON object")
    return document


_PARTIAL = ".partial"


def temporary_path(path: Path) -> Path:
    """Where a writer writes before the rename: hidden, in the same folder (so the rename is
    atomic), of this process (so parallel jobs never share one), with the real suffix (some
    libraries add their own otherwise)."""
    return path.with_name(f".{path.stem}.{os.getpid()}{_PARTIAL}{path.suffix}")


def final_name(path: Path) -> str:
    """The name a file written at ``temporary_path`` will have (a TRC header names its file)."""
    name = Path(path).name
    if name.startswith(".") and _PARTIAL in name:
        stem, suffix = name[1:].rsplit(_PARTIAL, 1)
        return stem.rsplit(".", 1)[0] + suffix
    return name
