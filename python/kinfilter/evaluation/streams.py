"""The streams compared on one input: the raw tracker, kinfilter's variants and the peers."""

from __future__ import annotations

import dataclasses
import time
from typing import Callable, Dict, Optional, Sequence, Tuple

import numpy as np

from kinfilter import _core
from kinfilter.evaluation import ablation, peers
from kinfilter.formats import Recording

PLACEMENTS = ("paper", "fit", "angles")
# The default placement's streams carry the plain names; the others get a suffix.
DEFAULT_PLACEMENT = _core.FilterConfig().placement.name


@dataclasses.dataclass(frozen=True)
class Stream:
    """positions_m (T, J, 3) m at the input's timestamps; bone_lengths_m (T, 8) the model's
    per-frame bone lengths (None for streams without a model); description one line for the
    reports; cost_s the wall time the whole recording took (0 for the raw stream)."""

    positions_m: np.ndarray
    bone_lengths_m: Optional[np.ndarray]
    description: str
    cost_s: float = 0.0


def kinfilter_stream(recording: Recording, learn: bool, placement: Optional[str],
                     overrides: Optional[dict] = None, bone_lengths: Optional[Sequence[float]] = None) -> Stream:
    """kinfilter on the recording, with learned or fixed lengths (``bone_lengths`` (8,) m, else
    Contini's); ``placement`` None keeps the configured default; ``overrides`` other config fields."""
    from kinfilter import Filter

    config = dict(overrides or {})
    if placement is not None:
        config["placement"] = placement
    model = Filter(recording.profile, config=config, bone_lengths=bone_lengths, learn=learn)
    start = time.perf_counter()
    trajectory = model.filter_sequence(recording.positions_m, recording.confidence, recording.timestamps_s)
    cost_s = time.perf_counter() - start
    lengths = ("lengths learned online (Algorithm 2)" if learn else
               "Contini's lengths of the default height" if bone_lengths is None else "lengths given")
    changed = "".join(f", {k} {v}" for k, v in sorted((overrides or {}).items()) if k != "placement")
    return Stream(
        trajectory.positions_m,
        np.asarray(trajectory.bone_lengths_m),
        f"kinfilter, {lengths}, placement {model.config.placement}{changed}",
        cost_s,
    )


def kinfilter_variants() -> Dict[str, Tuple[bool, Optional[str], dict]]:
    """name -> (learn, placement, overrides) of kinfilter_stream for each of kinfilter's streams:
    fixed_lengths and adaptive_lengths (the default placement), the same with each other
    placement (``fixed_lengths_paper``, ...), and the stages of ``evaluation.ablation``."""
    variants: Dict[str, Tuple[bool, Optional[str], dict]] = {}
    for learn, name in ((False, "fixed_lengths"), (True, "adaptive_lengths")):
        for placement in sorted(PLACEMENTS, key=lambda p: p != DEFAULT_PLACEMENT):  # the default first
            key = name if placement == DEFAULT_PLACEMENT else f"{name}_{placement}"
            variants[key] = (learn, placement, {})
    # Each stage's part (evaluation.ablation); its last row is adaptive_lengths, the defaults.
    for name, _, overrides in ablation.STAGES:
        variants.setdefault(name, (True, None, overrides))
    return variants


def all_streams(recording: Recording, progress: Callable[[str], None] = lambda message: None) -> Dict[str, Stream]:
    """raw, kinfilter's streams (``kinfilter_variants``) and the peers, all on the same input."""
    streams = {"raw": Stream(recording.positions_m, None, "the tracker's own joints")}
    for name, (learn, placement, overrides) in kinfilter_variants().items():
        progress(f"filtering: {name}")
        streams[name] = kinfilter_stream(recording, learn, placement, overrides)
    progress("filtering: peers")
    for name, peer in peers.PEERS.items():
        start = time.perf_counter()
        positions = peer.run(recording.positions_m, recording.timestamps_s)
        streams[name] = Stream(positions, None, peer.description, time.perf_counter() - start)
    return streams
