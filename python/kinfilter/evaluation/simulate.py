"""A tracker-failure simulator: the failure modes the paper describes (Sec. 1-3, Fig. 4) applied
to clean motion, so that Experiment 2 has occlusions to score. Every result it feeds is
simulated and is labelled so in the reports.

Failure modes, each with its setting in :class:`FailureSettings`:
- a hidden hand or elbow (the camera's ray to it passes through the torso or head first) is
  reported on the occluder's front surface, with the tracker's "inferred" confidence 0.5 (Fig. 4c);
- hand-centroid noise: the hand's pose moves its perceived centroid (Sec. 5.1.4);
- an object held in the hand lengthens the arm (Fig. 4d);
- dropped joints (missing, confidence 0);
- elbow wobble near full extension (Sec. 5.1.4: the elbow centroid oscillates most when the arm
  is stretched);
- left/right swaps of the arms;
- and a little sensor noise on every joint.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Callable, Dict, Tuple

import numpy as np

from kinfilter import _core
from kinfilter.evaluation import experiment2
from kinfilter.evaluation.experiment1 import GROUND_TRUTH_ACCELERATION_CUTOFF_HZ, bone_joints, lengths
from kinfilter.evaluation.metrics import JointError, SimulatedMetrics, SimulatedShares
from kinfilter.evaluation.streams import Stream, all_streams
from kinfilter.formats import Recording

_SIDES = ("Left", "Right")
_HAND = ("Wrist", "Hand", "HandTip", "Thumb")
_ARM = ("Shoulder", "Elbow") + _HAND


@dataclasses.dataclass(frozen=True)
class FailureSettings:
    hidden_confidence: float = 0.5
    torso_radius_m: float = 0.15
    head_radius_m: float = 0.11
    hand_noise_m: float = 0.02
    held_object_m: float = 0.10
    held_object_share: float = 0.15
    dropouts_per_s: float = 0.2
    wobble_m: float = 0.03
    wobble_below_flexion_rad: float = np.radians(25.0)
    swaps_per_s: float = 0.2
    sensor_noise_m: float = 0.005
    seed: int = 0


@dataclasses.dataclass(frozen=True)
class SimulatedTrial:
    """clean: the motion in the camera frame (camera at the origin, z its depth); tracked: what
    the simulated tracker reports; events: failure mode -> (T, J) frames and joints it hit;
    source: where the clean motion came from."""

    clean: Recording
    tracked: Recording
    events: Dict[str, np.ndarray]
    source: str


def camera_view(positions, camera_position, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """Positions (..., 3) in a camera frame: origin at the camera, z toward ``target``, y the
    world's ``up`` made orthogonal to z, x = y cross z."""
    c, goal, up = (np.asarray(v, float) for v in (camera_position, target, up))
    z = goal - c
    z /= np.linalg.norm(z)
    y = up - (up @ z) * z
    y /= np.linalg.norm(y)
    x = np.cross(y, z)
    return (np.asarray(positions, float) - c) @ np.stack([x, y, z]).T


def cmu_clean(bvh: Recording, distance_m: float = 3.0, camera_height_m: float = 0.9) -> Recording:
    """A CMU BVH recording (y up), read into the Kinect v2 layout (``kinfilter.read`` maps the
    CMU skeleton), seen from the side of its walk: the camera stands ``distance_m`` from the
    middle of the path, square to the walking direction, so the far arm passes behind the torso."""
    if bvh.profile != "kinect_v2":
        raise ValueError(f"bvh: expected a recording in the kinect_v2 layout (a CMU BVH read by kinfilter.read), "
                         f"got profile {bvh.profile!r}")
    profile = _core.profile("kinect_v2")
    positions = bvh.positions_m
    pelvis = positions[:, profile.pelvis]
    walk = pelvis[-1] - pelvis[0]
    walk[1] = 0.0
    if np.linalg.norm(walk) < 0.5:
        raise ValueError("bvh: expected a walk (the pelvis travelling at least 0.5 m) to view from the side")
    middle = pelvis.mean(axis=0)
    side = np.cross(walk / np.linalg.norm(walk), [0.0, 1.0, 0.0])
    camera = middle + distance_m * side
    camera[1] = camera_height_m
    target = np.array([middle[0], camera_height_m, middle[2]])
    return Recording(camera_view(positions, camera, target), np.ones(positions.shape[:2]),
                     bvh.timestamps_s, "kinect_v2", tuple(profile.joint_names))


STANDING_POSE = Path(__file__).with_name("standing_kinect_v2.csv")


def standing_pose() -> Recording:
    """The standing Kinect v2 pose (``standing_kinect_v2.csv``, the project's own) as a one-frame
    recording: camera frame, metres, the performer 2.5 m away and facing the camera."""
    profile = _core.profile("kinect_v2")
    pose = np.full((profile.joint_count, 3), np.nan)
    rows = [line for line in STANDING_POSE.read_text(encoding="utf-8").splitlines() if not line.startswith("#")]
    for row in rows[1:]:
        name, *xyz = row.split(",")
        pose[profile.joint_index(name)] = [float(v) for v in xyz]
    if not np.isfinite(pose).all():
        raise ValueError(f"{STANDING_POSE}: expected every joint of the kinect_v2 profile")
    return Recording(pose[None], np.ones((1, profile.joint_count)), np.zeros(1), "kinect_v2",
                     tuple(profile.joint_names))


def _rotation(axis, angle_rad):
    """(T, 3, 3) rotations by ``angle_rad`` (T,) about the unit ``axis`` ((3,) or (T, 3)): Rodrigues."""
    axis = np.broadcast_to(np.asarray(axis, float), (len(angle_rad), 3))
    k = np.zeros((len(angle_rad), 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
    k -= k.transpose(0, 2, 1)
    s, c = np.sin(angle_rad)[:, None, None], np.cos(angle_rad)[:, None, None]
    return np.eye(3) + s * k + (1 - c) * k @ k


def _turn(x, joints, pivot, rotation):
    """Rotates ``joints`` of ``x`` (T, J, 3) in place about ``pivot`` (T, 3) by ``rotation`` (T, 3, 3)."""
    x[:, joints] = pivot[:, None] + np.einsum("tij,tkj->tki", rotation, x[:, joints] - pivot[:, None])


def synthetic_clean(duration_s: float = 12.0, rate_hz: float = 30.0) -> Recording:
    """Clean motion the project makes itself, for a demo with no recording at hand: the standing
    pose's performer raising, bending and swinging both arms forward and back while the trunk
    turns +-60 degrees, so the far arm passes behind it. Every bone keeps its length (each segment only
    rotates about its parent joint), camera frame, metres."""
    rest = standing_pose()
    names = list(rest.joint_names)
    index = {n: i for i, n in enumerate(names)}
    t = np.arange(int(round(duration_s * rate_hz))) / rate_hz
    x = np.repeat(rest.positions_m, len(t), axis=0)
    right, up, toward_camera = np.eye(3)[0], np.eye(3)[1], -np.eye(3)[2]
    for side, sign, phase in (("Left", -1.0, 0.0), ("Right", 1.0, np.pi)):
        arm = [index[f"{p}{side}"] for p in ("Elbow",) + _HAND]
        forearm = arm[1:]
        shoulder, elbow = x[:, index[f"Shoulder{side}"]].copy(), index[f"Elbow{side}"]
        raise_rad = np.radians(55.0) * (1 - np.cos(2 * np.pi * t / 4.0 + phase))  # 0-110 deg sideways, 4 s
        reach_rad = np.radians(-40.0 + 55.0 * (1 - np.cos(2 * np.pi * t / 3.0 + phase)))  # 40 back to 70 forward, 3 s
        bend_rad = np.radians(10.0 + 45.0 * (1 - np.cos(2 * np.pi * t / 2.5 + phase)))  # 10-100 deg, 2.5 s
        # Abduction about the forward axis (its sign takes each arm away from the trunk), then flexion
        # about the lateral axis, then the elbow about the upper arm's own lateral axis.
        shoulder_rotation = _rotation(right, reach_rad) @ _rotation(toward_camera, -sign * raise_rad)
        _turn(x, arm, shoulder, shoulder_rotation)
        _turn(x, forearm, x[:, elbow], _rotation(shoulder_rotation @ right, bend_rad))
    upper_body = [index[n] for n in names if not n.startswith(("Hip", "Knee", "Ankle", "Foot", "SpineBase"))]
    _turn(x, upper_body, x[:, index["SpineBase"]], _rotation(up, np.radians(60.0) * np.sin(2 * np.pi * t / 6.0)))
    return Recording(x, np.ones(x.shape[:2]), t, "kinect_v2", tuple(names))


def _smooth_noise(rng, shape, sd, frames_correlation=5):
    """Gaussian noise of SD ``sd`` correlated over about ``frames_correlation`` frames (AR(1))."""
    rho = np.exp(-1.0 / frames_correlation)
    white = rng.normal(0.0, sd * np.sqrt(1 - rho ** 2), shape)
    out = np.empty(shape)
    out[0] = rng.normal(0.0, sd, shape[1:])
    for k in range(1, shape[0]):
        out[k] = rho * out[k - 1] + white[k]
    return out


def _spans(rng, frames, count, min_frames, max_frames):
    starts = rng.integers(0, max(frames - min_frames, 1), count)
    lengths = rng.integers(min_frames, max_frames + 1, count)
    return [(int(s), int(min(s + n, frames))) for s, n in zip(starts, lengths)]


def _first_hit(positions, radius_m, axis_from, axis_to, samples=64):
    """Per frame and joint, the distance along the camera ray at which it first enters a capsule
    (axis_from -> axis_to, radius), or inf. positions (T, K, 3), axis (T, 3)."""
    depth = np.linalg.norm(positions, axis=-1)
    fractions = np.linspace(0.0, 1.0, samples)
    points = positions[:, :, None, :] * fractions[None, None, :, None]
    axis = (axis_to - axis_from)[:, None, None, :]
    along = np.sum((points - axis_from[:, None, None, :]) * axis, axis=-1) / np.maximum(np.sum(axis * axis, -1), 1e-12)
    nearest = axis_from[:, None, None, :] + np.clip(along, 0.0, 1.0)[..., None] * axis
    inside = np.linalg.norm(points - nearest, axis=-1) < radius_m
    first = np.where(inside.any(axis=-1), np.argmax(inside, axis=-1), samples)
    return np.where(first < samples, fractions[np.minimum(first, samples - 1)] * depth, np.inf)


def simulate(clean: Recording, settings: FailureSettings = FailureSettings(), source: str = "") -> SimulatedTrial:
    """Applies the failure modes to ``clean`` (Kinect v2 layout, camera frame)."""
    if clean.profile != "kinect_v2":
        raise ValueError(f"clean: expected a recording in the kinect_v2 layout, got profile {clean.profile!r}")
    rng = np.random.default_rng(settings.seed)
    names = list(clean.joint_names)
    index = {n: i for i, n in enumerate(names)}
    x = clean.positions_m.copy()
    confidence = np.ones(x.shape[:2])
    frames = len(x)
    period_s = float(np.median(np.diff(clean.timestamps_s)))
    events = {m: np.zeros(x.shape[:2], bool) for m in
              ("hidden", "hand_noise", "held_object", "dropped", "elbow_wobble", "swapped")}

    # Hidden joints: the camera sees the torso's (or head's) front surface where they are.
    occludable = [index[f"{p}{s}"] for s in _SIDES for p in ("Elbow",) + _HAND]
    p = x[:, occludable]
    hit = np.minimum(
        _first_hit(p, settings.torso_radius_m, x[:, index["SpineBase"]], x[:, index["SpineShoulder"]]),
        _first_hit(p, settings.head_radius_m, x[:, index["Head"]], x[:, index["Head"]]),
    )
    depth = np.linalg.norm(p, axis=-1)
    # An occluder less than 3 cm in front is the joint touching it, not hiding it.
    hidden = hit < depth - 0.03
    surface = p / depth[..., None] * np.where(hidden, hit, depth)[..., None]
    x[:, occludable] = surface
    confidence[:, occludable] = np.where(hidden, settings.hidden_confidence, 1.0)
    events["hidden"][:, occludable] = hidden

    for side in _SIDES:
        hand = [index[f"{p}{side}"] for p in _HAND]
        elbow, wrist, shoulder = (index[f"{p}{side}"] for p in ("Elbow", "Wrist", "Shoulder"))
        forearm = clean.positions_m[:, wrist] - clean.positions_m[:, elbow]
        forearm /= np.linalg.norm(forearm, axis=1, keepdims=True)
        # Objects held for 1-2 s at a time, on this side for ``held_object_share`` of the frames.
        span = (max(1, int(1.0 / period_s)), max(1, int(2.0 / period_s)))
        count = int(round(settings.held_object_share * frames / (0.5 * (span[0] + span[1]))))
        for start, stop in _spans(rng, frames, count, *span):
            x[start:stop, hand] += settings.held_object_m * forearm[start:stop, None]
            events["held_object"][start:stop, hand] = True
        x[:, hand] += _smooth_noise(rng, (frames, 3), settings.hand_noise_m)[:, None]
        events["hand_noise"][:, hand] = True
        upper = clean.positions_m[:, elbow] - clean.positions_m[:, shoulder]
        flexion = np.arccos(np.clip(np.sum(upper * forearm, 1) / np.linalg.norm(upper, axis=1), -1, 1))
        near_straight = np.clip(1.0 - flexion / settings.wobble_below_flexion_rad, 0.0, 1.0)
        wobble = _smooth_noise(rng, (frames, 3), settings.wobble_m, 3)
        wobble -= np.sum(wobble * upper, 1, keepdims=True) * upper / np.sum(upper * upper, 1, keepdims=True)
        x[:, elbow] += near_straight[:, None] * wobble
        events["elbow_wobble"][:, elbow] = near_straight > 0

    x += rng.normal(0.0, settings.sensor_noise_m, x.shape)

    left = [index[f"{p}Left"] for p in _ARM]
    right = [index[f"{p}Right"] for p in _ARM]
    for start, stop in _spans(rng, frames, int(round(settings.swaps_per_s * period_s * frames)), max(1, int(0.1 / period_s)), max(1, int(0.3 / period_s))):
        x[start:stop, left + right] = x[start:stop, right + left]
        confidence[start:stop, left + right] = confidence[start:stop, right + left]
        events["swapped"][start:stop, left + right] = True

    droppable = left + right + [index[f"{p}{s}"] for s in _SIDES for p in ("Knee", "Ankle")]
    for start, stop in _spans(rng, frames, int(round(settings.dropouts_per_s * period_s * frames)), max(1, int(0.2 / period_s)), max(1, int(0.8 / period_s))):
        joint = int(rng.choice(droppable))
        x[start:stop, joint] = np.nan
        confidence[start:stop, joint] = 0.0
        events["dropped"][start:stop, joint] = True

    tracked = dataclasses.replace(clean, positions_m=x, confidence=confidence)
    return SimulatedTrial(clean, tracked, events, source)


def keraal_clean(result) -> Recording:
    """Clean Kinect v2 motion from a paired KERAAL trial through Experiment 1, in the Kinect's
    camera frame at the reference clock: the SCoRE joint centres where the ground truth has
    them; the other joints from the aligned Kinect low-passed at 6 Hz, the hand, hand tip and
    thumb carried along with the ground-truth wrist."""
    from scipy.signal import butter, filtfilt

    names = list(result.joint_names)
    t = result.truth.timestamps_s
    kinect = result.aligned["raw"]
    ok = np.isfinite(kinect).all(axis=(1, 2))
    for joint in result.truth.joints.values():
        ok &= np.isfinite(joint).all(axis=1)
    t, kinect = t[ok], kinect[ok]
    rate_hz = 1.0 / float(np.median(np.diff(t)))
    b, a = butter(2, GROUND_TRUTH_ACCELERATION_CUTOFF_HZ / (0.5 * rate_hz))
    x = filtfilt(b, a, kinect, axis=0)
    smooth = x.copy()
    for joint, centre in result.truth.joints.items():
        x[:, names.index(joint)] = centre[ok]
    for side in _SIDES:
        wrist = names.index(f"Wrist{side}")
        for follower in ("Hand", "HandTip", "Thumb"):
            j = names.index(f"{follower}{side}")
            x[:, j] = x[:, wrist] + smooth[:, j] - smooth[:, wrist]
    inverse = np.linalg.inv(result.alignment.transform)
    camera = x @ inverse[:3, :3].T + inverse[:3, 3]
    return Recording(camera, np.ones(camera.shape[:2]), t - t[0], "kinect_v2", tuple(names))


def evaluate(trial: SimulatedTrial, progress: Callable[[str], None] = lambda message: None
             ) -> Tuple[SimulatedMetrics, Dict[str, Stream]]:
    """(metrics, streams): every stream on the simulated tracker, scored against the clean motion: per-joint errors
    (the Table 1 analogue), bone-length SD, and Experiment 2's categories (torso, Theta_d
    100 mm; head, 50 mm), overall and over the frames where the hand was hidden."""
    names = list(trial.clean.joint_names)
    streams = all_streams(trial.tracked, progress)
    joints = [f"{p}{s}" for s in _SIDES for p in ("Shoulder", "Elbow", "Wrist")]
    camera = np.zeros(3)
    references = {"torso": (experiment2.TORSO_JOINTS, experiment2.THETA_TORSO_M),
                  "head": ("Head", experiment2.THETA_HEAD_M)}
    groups = {"hands": list(experiment2.HANDS), "elbows": list(experiment2.ELBOWS)}
    labelled = groups["hands"] + groups["elbows"]
    truth_labels = {r: experiment2.label_joints(trial.clean.positions_m, names, camera, ref, theta, labelled)
                    for r, (ref, theta) in references.items()}
    hidden_labels = {r: {j: np.where(trial.events["hidden"][:, names.index(j)], labels[j], -1) for j in labelled}
                     for r, labels in truth_labels.items()}
    bones = bone_joints("kinect_v2")
    errors, shares, bone_sd = {}, {}, {}
    # Every stream is scored over the same frames: those where each of them has the joint (the
    # simulated tracker has none where it dropped it).
    common = {joint: np.logical_and.reduce([np.isfinite(s.positions_m[:, names.index(joint)]).all(axis=1)
                                            for s in streams.values()]) for joint in joints}
    for name, stream in streams.items():
        errors[name] = {}
        for joint in joints:
            j = names.index(joint)
            gap = np.linalg.norm(stream.positions_m[common[joint], j] - trial.clean.positions_m[common[joint], j], axis=1)
            errors[name][joint] = JointError(float(gap.mean() * 100), float(gap.std() * 100))
        by_reference = {}
        for r, (ref, theta) in references.items():
            labels = experiment2.label_joints(stream.positions_m, names, camera, ref, theta, labelled)
            by_reference[r] = experiment2.share_correct(truth_labels[r], labels, groups)
            by_reference[f"{r}_hidden_frames"] = experiment2.share_correct(hidden_labels[r], labels, groups)
        shares[name] = SimulatedShares(**by_reference)
        bone_sd[name] = {
            b: float(np.nanstd(lengths(stream.positions_m, names, pair)) * 1e3) for b, pair in bones.items() if b.startswith(("upper", "fore"))}
    metrics = SimulatedMetrics(trial.source, int(len(trial.clean.timestamps_s)),
                               {m: int(v.any(axis=1).sum()) for m, v in trial.events.items()}, errors, shares, bone_sd)
    return metrics, streams
