"""What every ``kinfilter`` subcommand shares: argument types, progress, and the command line's
words for the library's keywords. The subcommands import it; it imports none of them."""

from __future__ import annotations

import argparse
import re
import sys

# The library names its arguments by their Python keywords (``body_id=``); a command line user
# knows them by their flags, so the command line says those.
# Each keyword as a message writes it: ``body_id=`` when it asks for one, ``body_id:`` when it
# judges one (both match the name with an optional "="); ``format=`` alone, since the writers'
# ``format:`` is the output's (--format, the same word).
FLAGS = {"format=": "--input-format", "body_id": "--body", "unit_m": "--unit", "profile=": "--profile",
         "Config.output_rate_hz": "--output-rate", "video=": "--video", "camera=": "--camera"}
_KEYWORDS = re.compile("|".join(re.escape(k) if k.endswith("=") or "." in k else rf"\b{re.escape(k)}\b=?"
                                for k in FLAGS))


def in_flags(message: str) -> str:
    """``message`` with each of the library's keywords (:data:`FLAGS`) in its flag's words."""
    return _KEYWORDS.sub(lambda match: FLAGS.get(match.group(0)) or FLAGS[match.group(0).rstrip("=")], message)


def progress(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def count_of(unit: str, units: str):
    """An argparse type: a whole number of ``units``, at least 1."""

    def count(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number of {units}, got {text!r}") from None
        if value < 1:
            raise argparse.ArgumentTypeError(f"expected at least 1 {unit}, got {value}")
        return value

    return count
