"""The public names changed in 0.2 (``positions`` is ``positions_m``, ``DepthFrame`` is
``DepthImage``): the old names stay one release as aliases that warn, and go in 0.3."""

from __future__ import annotations

import warnings


def warn_renamed(old: str, new: str) -> None:
    """The DeprecationWarning of an old name, ``old`` (``"Pose.positions"``), at its caller's caller."""
    warnings.warn(f"{old} is deprecated and goes in kinfilter 0.3: use {new}", DeprecationWarning, stacklevel=3)


def renamed(old: str, new: str) -> property:
    """A read-only property ``old`` that gives ``new`` with a DeprecationWarning."""

    def get(self):
        warn_renamed(f"{type(self).__name__}.{old}", f".{new}")
        return getattr(self, new)

    return property(get, doc=f"Deprecated alias of ``{new}`` (until kinfilter 0.3).")
