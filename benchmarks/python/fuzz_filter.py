"""A fuzz run of the Python surface, ``Filter.update`` and ``Filter.filter_sequence``, over real
motion (the KERAAL Kinect v2 and the Azure Kinect recordings) spoiled the ways trackers and
callers spoil it: NaN in any coordinate, inf, 1e12, teleports, left/right swaps, zero confidence,
a first frame in millimetres, duplicate and backward times, huge gaps, int / float32 /
non-contiguous arrays, wrong shapes, ragged lists, 10**400. It counts:

- crashes: a worker process that died by a signal (uncaught_errors: one that stopped on a
  Python exception or warning nothing else counted);
- non-finite output positions or joint angles;
- bone violations (a bone off the model's length by more than 1e-6 m) and limit violations
  (flexion or elevation beyond the model's limit by more than 1e-9 rad);
- penetrations: poses with two checked segments inside each other by more than 1 mm, with the
  shapes of the pose's own bone lengths (wherever those are known: not at another output rate);
- wrong errors: a bad call that raised another type than ValueError, a message that does not
  start with the argument's name, a bad call accepted, or a good call refused;
- state changes: a filter that answered differently after a rejected call than its twin that
  never saw it.

Not for CI (minutes): ``.venv/bin/python benchmarks/python/fuzz_filter.py --frames 1000000``
"""

from __future__ import annotations

import argparse
import collections
import concurrent.futures
import json
import subprocess
import sys
import time
import warnings

import numpy as np

LENGTH_TOLERANCE_M = 1e-6  # as the property tests: three orders above the rounding of a norm
ANGLE_TOLERANCE_RAD = 1e-9
PENETRATION_TOLERANCE_M = 1e-3  # "penetration at most 1 mm"
COUNTERS = ("frames", "poses", "bad_calls", "crashes", "non_finite", "bone_violations", "limit_violations",
            "penetrations", "too_many_poses", "uncaught_errors", "wrong_type", "wrong_message", "bad_accepted",
            "good_refused", "state_changed")


def _recordings():
    import kinfilter
    from kinfilter import datasets

    kinect = kinfilter.read(datasets.keraal("Kinect", "CTK"))
    azure = kinfilter.read(datasets.path("azure_kinect/azure_positions.csv"))
    return [("kinect_v2", kinect.positions_m, np.ones(kinect.positions_m.shape[:2])),
            ("azure_kinect", azure.positions_m, azure.confidence)]


def _spoil(rng, profile, positions, confidence):
    """The stream's frames with a tracker's faults in them."""
    p, c = positions.copy(), confidence.copy()
    frames, joints = p.shape[:2]
    for value, rate in ((np.nan, 0.05), (np.inf, 0.02), (-np.inf, 0.01), (1e12, 0.02)):
        hit = rng.random(frames) < rate
        p[hit, rng.integers(0, joints, hit.sum()), rng.integers(0, 3, hit.sum())] = value
    teleport = rng.random(frames) < 0.03
    p[teleport, rng.integers(0, joints, teleport.sum())] += rng.uniform(-2, 2, (teleport.sum(), 3))
    left, right = profile.limbs[0], profile.limbs[1]
    for k in np.flatnonzero(rng.random(frames) < 0.02):
        for a, b in ((left.root, right.root), (left.middle, right.middle), (left.end, right.end)):
            p[k, [a, b]] = p[k, [b, a]]
    c[rng.random((frames, joints)) < 0.05] = 0.0
    c[rng.random(frames) < 0.02] = 0.0
    return p, c


def _timestamps(rng, frames):
    steps = np.full(frames, 1 / 30.0)
    gaps = rng.random(frames) < 0.01
    steps[gaps] = 10.0 ** rng.uniform(0, 6, gaps.sum())
    return np.cumsum(steps) - steps[0]


def _as_given(rng, array):
    """The same numbers as a caller might hand them over."""
    kind = rng.integers(0, 5)
    if kind == 4 and np.isin(array, (0.0, 1.0)).all():
        return array.astype(np.int64)  # a confidence of tracked / not tracked
    if kind == 1 and np.isfinite(array).all() and (np.abs(array) < 1e6).all():
        return array.astype(np.float32)
    if kind == 2:
        return np.asfortranarray(array)
    if kind == 3:
        doubled = np.repeat(array, 2, axis=-1)
        return doubled[..., ::2]  # a strided view
    return array


def _check_poses(count, positions, angles, lengths, model, profile, config):
    """Counts non-finite, bone and limit violations of poses (T, J, 3), angles (T, A), the bone
    lengths each pose must have (T, 8) (None: not checked), and the poses whose segments
    penetrate by more than PENETRATION_TOLERANCE_M, with the shapes of their own bone lengths
    and the filter's ``config``'s self-collision (checked where the lengths are known)."""
    from kinfilter import _core

    finite = np.isfinite(positions).all(axis=(1, 2)) & np.isfinite(angles).all(axis=1)
    count["non_finite"] += int((~finite).sum())
    count["poses"] += len(positions)
    positions, angles = positions[finite], angles[finite]
    if lengths is not None:
        lengths = lengths[finite]
    for l, limb in enumerate(profile.limbs):
        upper = np.linalg.norm(positions[:, limb.middle] - positions[:, limb.root], axis=1)
        lower = np.linalg.norm(positions[:, limb.end] - positions[:, limb.middle], axis=1)
        if lengths is not None:
            bad = (np.abs(upper - lengths[:, 2 * l]) > LENGTH_TOLERANCE_M) | (
                np.abs(lower - lengths[:, 2 * l + 1]) > LENGTH_TOLERANCE_M)
            count["bone_violations"] += int(bad.sum())
        limits = model.limits(_core.Limb(l))
        plane, elevation, _, flexion = angles[:, 4 * l:4 * l + 4].T
        over = flexion > limits.max_flexion_rad + ANGLE_TOLERANCE_RAD
        # Near the pole overhead a higher elevation can be the allowed one (a meridian allowed
        # whole), so the tolerance is tried on both sides.
        over |= ~np.array([any(limits.elevation_allowed(x, e + d) for d in (-ANGLE_TOLERANCE_RAD, ANGLE_TOLERANCE_RAD))
                           for x, e in zip(plane, elevation)], bool)
        count["limit_violations"] += int(over.sum())
    if lengths is not None and config.collision_enabled:
        rows, pose_row = np.unique(lengths, axis=0, return_inverse=True)
        for i, row in enumerate(rows):
            shapes = _core.SelfCollision(profile, _core.BodyModel.from_lengths(list(row)), config.core().collision)
            count["penetrations"] += sum(shapes.max_penetration_m(pose) > PENETRATION_TOLERANCE_M
                                         for pose in positions[pose_row.ravel() == i])


def _expect_error(count, call, name):
    """A bad call: a ValueError whose message starts with ``name``."""
    count["bad_calls"] += 1
    try:
        call()
    except ValueError as error:
        if not str(error).startswith(name):
            count["wrong_message"] += 1
        return
    except Exception:  # noqa: BLE001 - counting what the filter must never raise
        count["wrong_type"] += 1
        return
    count["bad_accepted"] += 1


def _bad_calls(rng, f, frame, confidence, t_previous, first):
    """A random bad call on ``f`` and the argument name its error must start with."""
    joints = frame.shape[0]
    choices = [
        (lambda: f.update(frame, confidence, t_previous), "t_s = "),
        (lambda: f.update(frame, confidence, t_previous - rng.random()), "t_s = "),
        (lambda: f.update(frame, confidence, 10**400), "t_s = "),
        (lambda: f.update(frame[:-1], confidence, None), "positions: "),
        (lambda: f.update(frame[:, :2], confidence, None), "positions: "),
        (lambda: f.update(frame.tolist()[:-1] + [[0.0, 1.0]], confidence, None), "positions: "),
        (lambda: f.update(frame, np.ones(joints + 1), None), "confidence: "),
        (lambda: f.update(frame, np.full(joints, 1.5), None), "confidence["),
        (lambda: f.update(frame.astype(complex), confidence, None), "positions: "),
    ]
    if first:
        choices.append((lambda: f.update(frame * 1000.0, confidence, 0.0), "positions: "))
    if t_previous is None:  # no time yet: the time errors need one
        choices = [c for c in choices if c[1] != "t_s = "]
    return choices[rng.integers(0, len(choices))]


def _stream(count, rng, recordings):
    import kinfilter
    from kinfilter import _core

    name, positions, confidence = recordings[rng.integers(0, len(recordings))]
    profile = _core.profile(name)
    length = int(rng.integers(20, min(200, len(positions))))
    start = int(rng.integers(0, len(positions) - length + 1))
    p, c = _spoil(rng, profile, positions[start:start + length], confidence[start:start + length])
    t = _timestamps(rng, length)
    config = {"interpolation": ["cubic", "linear", "none"][rng.integers(0, 3)],
              "placement": ["paper", "fit"][rng.integers(0, 2)],
              "stand_in_mode": ["hold", "predict"][rng.integers(0, 2)]}
    if rng.random() < 0.3:  # the whole recording at once, learning or not, maybe at another rate
        rate = 100.0 if rng.random() < 0.3 else 0.0
        f = kinfilter.Filter(name, {**config, "output_rate_hz": rate}, learn=bool(rng.integers(0, 2)))
        if rng.random() < 0.1:
            _expect_error(count, lambda: f.filter_sequence(p * 1000.0, c, t), "frame 0: positions: ")
        traj = f.filter_sequence(_as_given(rng, p), _as_given(rng, c), t)
        count["frames"] += length
        lengths = traj.bone_lengths_m if rate == 0.0 else None
        _check_poses(count, traj.positions_m, traj.joint_angles_rad, lengths, f._core.model, profile, f.config)
        # A gap beyond max_gap_s is not filled: at most max_gap_s of output ticks per frame.
        if rate and len(traj.timestamps_s) > length * (f.config.max_gap_s * rate + 1) + 1:
            count["too_many_poses"] += 1
        return
    # Streaming, with fixed lengths (so each pose's bones are known) and a twin that never sees the
    # bad calls.
    f = kinfilter.Filter(name, config, learn=False)
    twin = kinfilter.Filter(name, config, learn=False)
    out, t_previous = [], None
    for k in range(length):
        if rng.random() < 0.05:
            call, expected = _bad_calls(rng, f, p[k], c[k], t_previous, k == 0)
            _expect_error(count, call, expected)
        frame, conf = _as_given(rng, p[k]), _as_given(rng, c[k])
        try:
            a = f.update(frame, conf, t[k])
        except Exception:  # noqa: BLE001 - a good frame refused is what this counts
            count["good_refused"] += 1
            return
        b = twin.update(frame, conf, t[k])
        if (a is None) != (b is None) or (a is not None and not np.array_equal(a.positions_m, b.positions_m)):
            count["state_changed"] += 1
            return
        if a is not None:
            out.append(a)
        t_previous = t[k]
        count["frames"] += 1
    tail = f.flush()
    positions_out = np.array([x.positions_m for x in out] + list(tail.positions_m)).reshape(-1, profile.joint_count, 3)
    angles_out = np.array([x.joint_angles_rad for x in out] + list(tail.joint_angles_rad)).reshape(
        len(positions_out), -1)
    lengths = np.tile(np.array(f._core.model.bone_lengths_m), (len(positions_out), 1))
    _check_poses(count, positions_out, angles_out, lengths, f._core.model, profile, f.config)


def _worker(seed: int, frames: int) -> dict:
    warnings.simplefilter("error")  # a warning leaking to the user is a finding too
    rng = np.random.default_rng(seed)
    recordings = _recordings()
    count = collections.Counter()
    while count["frames"] < frames:
        _stream(count, rng, recordings)
    return dict(count)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=1_000_000)
    parser.add_argument("--chunk", type=int, default=50_000, help="frames per worker process")
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--worker", type=int, metavar="SEED", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker is not None:
        print(json.dumps(_worker(args.worker, args.chunk)))
        return
    chunks = max(1, -(-args.frames // args.chunk))
    total = collections.Counter()
    start = time.perf_counter()

    # Each chunk in its own interpreter, so that a crash is counted, not the end of the run.
    def run(k: int) -> None:
        done = subprocess.run([sys.executable, __file__, "--worker", str(args.seed * 1000 + k),
                               "--chunk", str(args.chunk)], capture_output=True, text=True)
        if done.returncode != 0:
            print(f"chunk {k}: exit status {done.returncode}: {done.stderr.strip()[-2000:]}")
            # Killed by a signal is a crash of the core; a traceback, a Python error the
            # counters above do not catch (an uncaught warning, or the harness itself).
            total["crashes" if done.returncode < 0 else "uncaught_errors"] += 1
            return
        total.update(json.loads(done.stdout))

    with concurrent.futures.ThreadPoolExecutor(args.processes) as pool:
        list(pool.map(run, range(chunks)))
    print(f"fuzz_filter: {time.perf_counter() - start:.0f} s, seed {args.seed}")
    for key in COUNTERS:
        print(f"  {key:18s} {total[key]}")


if __name__ == "__main__":
    main()
