"""The public fields renamed in 0.2 to carry their units (``positions`` is ``positions_m``): the
old names stay one release as read-only aliases that warn, and go in 0.3."""

from __future__ import annotations

import warnings


def renamed(old: str, new: str) -> property:
    """A read-only property ``old`` that gives ``new`` with a DeprecationWarning."""

    def get(self):
        warnings.warn(f"{type(self).__name__}.{old} is deprecated and goes in kinfilter 0.3: use .{new}",
                      DeprecationWarning, stacklevel=2)
        return getattr(self, new)

    return property(get, doc=f"Deprecated alias of ``{new}`` (until kinfilter 0.3).")
